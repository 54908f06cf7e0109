"""The contact rule: which taxels a MuJoCo contact activates, and the outcome of one movement.

A taxel is a raised pad of height ``h`` (1 mm) on a skin module, of the shape its part's
:class:`~selftouch.skin.layout.TaxelFootprint` gives (a disc of 2.2 mm on high-res skin, the 15 x 15 mm
square on low-res skin). A contact of a geom of curvature radius ``rho`` (sphere, capsule or cylinder
radius; 0 for flat geoms) at point ``p`` of a module face touches every pad whose footprint lies
within ``sqrt(2 rho h - h^2)`` of ``p``: the reach of a body of that radius resting on the pads.
The *touched taxel* (one per movement, as the original reported) is the activated taxel nearest the
deepest skin contact point that activates any taxel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from selftouch.robot.description import RobotDescription
from selftouch.simulation.model import casing_body_name, module_mesh_name
from selftouch.skin.layout import SkinPart

__all__ = ["Mode", "SkinContact", "ReachOutcome", "ContactReader", "geom_roles"]

Mode = Literal["fast", "physical"]


@dataclass(frozen=True)
class SkinContact:
    """One skin contact that activated taxels.

    Args:
        taxel: the activated taxel nearest the contact point.
        geom: role of the robot geometry touching the skin (``tip``, ``pen``, ``hand``, ``casing``,
            ``skin`` (another part's skin module), ``forearm``, ``upper_arm``, ``body``).
        geom_name: that geom's name.
        limb: the limb that geometry belongs to (``r_arm``, ``l_arm``, ``head``, ``body``).
        depth: penetration depth (m, >= 0).
    """

    taxel: int
    geom: str
    geom_name: str
    limb: str
    depth: float


def _floats(values: np.ndarray) -> list[float]:
    return [float(x) for x in values]


@dataclass(frozen=True)
class ReachOutcome:
    """The result of one movement.

    Args:
        part: skin part of the touched taxel, or ``None`` when no taxel was touched.
        taxel: the touched taxel (index within ``part``), or ``None``.
        activated: every activated taxel, per part: ``{part: (taxel, ...)}``.
        contact_geom: role of the robot geometry that made the reported touch (``tip``, ``pen``,
            ``hand``, ``forearm``, ``upper_arm``, ``casing``), or ``None``.
        contact_geom_name: name of that geom, or ``None``.
        contacts: number of contacts of the moving limbs at the end of the movement.
        final_q: ``(n_joints,)`` the final posture (rad) of the body's joints (``Body.joint_names``).
        commanded_q: ``(n_joints,)`` the commanded target (rad), clipped to the joint limits.
        target_q: ``(n_joints,)`` the target actually sent to the servos: the command plus the
            motor noise, clipped to the limits (equal to ``commanded_q`` without noise).
        steps: simulation steps (physical) or collision checks (fast) used.
        clipped: names of commanded joints that were clipped to their limits.
        settled: physical mode: whether the hand came to rest before the timeout (fast: True).
        mode: motion mode used (``"static"``: contacts of a posture held still, no movement).
        touches: per part, every skin contact that activated taxels, deepest first.
    """

    part: str | None
    taxel: int | None
    activated: dict[str, tuple[int, ...]]
    contact_geom: str | None
    contact_geom_name: str | None
    contacts: int
    final_q: np.ndarray
    commanded_q: np.ndarray
    target_q: np.ndarray
    steps: int
    clipped: tuple[str, ...]
    settled: bool
    mode: Literal["fast", "physical", "static"]
    touches: dict[str, tuple[SkinContact, ...]] = field(default_factory=dict)

    @property
    def touched(self) -> bool:
        """Whether any taxel was touched."""
        return self.taxel is not None

    def to_dict(self) -> dict:
        """Plain JSON-able data."""
        return {
            "part": self.part,
            "taxel": self.taxel,
            "activated": {k: list(v) for k, v in self.activated.items()},
            "contact_geom": self.contact_geom,
            "contact_geom_name": self.contact_geom_name,
            "contacts": self.contacts,
            "final_q": _floats(self.final_q),
            "commanded_q": _floats(self.commanded_q),
            "target_q": _floats(self.target_q),
            "steps": self.steps,
            "clipped": list(self.clipped),
            "settled": self.settled,
            "mode": self.mode,
            "touches": {
                part: [
                    {
                        "taxel": c.taxel,
                        "geom": c.geom,
                        "geom_name": c.geom_name,
                        "limb": c.limb,
                        "depth": c.depth,
                    }
                    for c in contacts
                ]
                for part, contacts in self.touches.items()
            },
        }


@dataclass
class _ModuleInfo:
    part: str
    module: int
    body: int  # MuJoCo body id carrying the casing


@dataclass(frozen=True)
class Touches:
    """The skin touches read off a MuJoCo state."""

    activated: dict[str, tuple[int, ...]]
    touches: dict[str, tuple[SkinContact, ...]]
    deepest: tuple[str, SkinContact] | None
    contacts: int


def geom_roles(robot: RobotDescription) -> dict[str, tuple[str, str]]:
    """Role and limb (link group) of every collision geom of ``robot``'s full model, by name."""
    roles: dict[str, tuple[str, str]] = {
        g.name: (g.role, link.group) for link in robot.links for g in link.geoms
    }
    for spec in robot.skin:
        roles.update({g.name: (g.role, spec.group) for g in spec.backing})
        roles.update(
            {module_mesh_name(spec.name, k): ("skin", spec.group) for k in range(len(spec.modules))}
        )
    return roles


class ContactReader:
    """Reads the skin touches off the contacts of a model generated from ``robot``.

    Args:
        model: the compiled MuJoCo model.
        robot: the robot description it was generated from.
        skin: the skin parts built into the model, by name.
        sensing: the parts whose taxels sense (the others are inert collision geometry).
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        robot: RobotDescription,
        skin: dict[str, SkinPart],
        sensing: tuple[str, ...],
    ) -> None:
        m = model
        self.model = model
        self.skin = skin
        self.sensing = set(sensing)
        self.module_of_geom: dict[int, _ModuleInfo] = {}
        built = {m.geom(g).name for g in range(m.ngeom)}  # a pruned model lacks some modules
        for part in skin.values():
            body = m.body(casing_body_name(part.name)).id
            for k in range(part.n_modules):
                if module_mesh_name(part.name, k) not in built:
                    continue
                gid = m.geom(module_mesh_name(part.name, k)).id
                self.module_of_geom[gid] = _ModuleInfo(part.name, k, body)
        #: role (``tip``, ``pen``, ``skin``, ...) and limb (``r_arm``, ``body``, ...) of every geom
        self.role: dict[int, str] = {}
        self.limb: dict[int, str] = {}
        self.radius = np.zeros(m.ngeom)
        roles = geom_roles(robot)
        curved = {
            int(mujoco.mjtGeom.mjGEOM_SPHERE),
            int(mujoco.mjtGeom.mjGEOM_CAPSULE),
            int(mujoco.mjtGeom.mjGEOM_CYLINDER),
        }
        for gid in range(m.ngeom):
            self.role[gid], self.limb[gid] = roles.get(m.geom(gid).name, ("body", "body"))
            if int(m.geom_type[gid]) in curved:
                self.radius[gid] = m.geom_size[gid, 0]
        # per module: pad in-plane coordinates and taxel indices
        self.module_taxels: dict[tuple[str, int], tuple[np.ndarray, np.ndarray]] = {}
        for part in skin.values():
            planar = part.pad_plane_coordinates()
            for k in range(part.n_modules):
                idx = np.flatnonzero(part.triangle == k)
                self.module_taxels[(part.name, k)] = (idx, planar[idx])

    def read(self, data: mujoco.MjData) -> Touches:
        """The touches of the contacts in ``data`` (positions and contacts must be current)."""
        activated: dict[str, set[int]] = {}
        touches: dict[str, list[SkinContact]] = {}
        for c in range(int(data.ncon)):
            contact = data.contact[c]
            g1, g2 = int(contact.geom[0]), int(contact.geom[1])
            for skin_geom, other in ((g1, g2), (g2, g1)):
                info = self.module_of_geom.get(skin_geom)
                if info is None or info.part not in self.sensing:
                    continue
                hits, nearest = self.taxels_at(data, info, contact.pos, self.radius[other])
                if hits.size == 0:
                    continue
                activated.setdefault(info.part, set()).update(int(h) for h in hits)
                touches.setdefault(info.part, []).append(
                    SkinContact(
                        taxel=int(nearest),
                        geom=self.role[other],
                        geom_name=self.model.geom(other).name,
                        limb=self.limb[other],
                        depth=max(0.0, -float(contact.dist)),
                    )
                )
        ordered = {
            part: tuple(sorted(found, key=lambda t: -t.depth))
            for part, found in sorted(touches.items())
        }
        deepest = max(
            ((part, found[0]) for part, found in ordered.items()),
            key=lambda item: item[1].depth,
            default=None,
        )
        return Touches(
            activated={k: tuple(sorted(v)) for k, v in sorted(activated.items())},
            touches=ordered,
            deepest=deepest,
            contacts=int(data.ncon),
        )

    def taxels_at(
        self, data: mujoco.MjData, info: _ModuleInfo, point: np.ndarray, radius: float
    ) -> tuple[np.ndarray, int]:
        """Taxels of a module activated by a contact at world ``point``; and the nearest taxel."""
        skin = self.skin[info.part]
        rot = data.xmat[info.body].reshape(3, 3)
        local = rot.T @ (point - data.xpos[info.body])
        rel = skin.module_rotations[info.module].T @ (local - skin.module_centres[info.module])
        idx, planar = self.module_taxels[(info.part, info.module)]
        height = skin.footprint.thickness
        reach = math.sqrt(max(2.0 * radius * height - height**2, 0.0))
        offset = planar - rel[:2]
        hit = skin.footprint.gap(offset) <= reach
        if not hit.any():
            return idx[hit], -1
        centre_distance = np.where(hit, np.linalg.norm(offset, axis=1), np.inf)
        return idx[hit], int(idx[np.argmin(centre_distance)])
