"""Does the model built in code (MjSpec) move like the XML model it replaced? Both collision rules.

Usage: python benchmarks/model_equivalence.py [--record [--source COMMIT]] [--prune]

Runs the physical mode without noise, right arm, on the 1000 fixed targets of
``reference_outcomes.py`` at both skin resolutions, and compares with the outcomes the XML-built
model gave (commit 52e5474, MuJoCo 4.0.1): under ``collisions="hand"`` against
``data/hand_rule_reference.json`` (touched taxel, activated taxels, and the sha256 of the final
postures' float64 bytes, so "bit-identical" is checked, not only "same taxel"), under
``collisions="all"`` against ``data/physical_reference.json`` (touched taxel). ``--record`` rewrites
``data/hand_rule_reference.json`` from the selftouch on PYTHONPATH. ``--prune`` runs the task's
pruned model (``BodyConfig.prune``, the default) against the same references: pruning
leaves every possible contact as it was, so the figures (and the final postures' bits) must not
change.

The LAST line printed is one JSON object: ``{"hand_low", "hand_high", "all_low", "all_high"}``
(fractions of targets with the reference outcome) and ``"final_q_identical_low"``,
``"final_q_identical_high"`` (the hand rule's final postures, bit for bit).
"""

from __future__ import annotations

import argparse
import hashlib
import json
from pathlib import Path

import numpy as np
from reference_outcomes import digest, reference_targets

from selftouch.simulation import Body, BodyConfig, ReachOutcome

DATA = Path(__file__).parent / "data"
HAND_REFERENCE = DATA / "hand_rule_reference.json"
ALL_REFERENCE = DATA / "physical_reference.json"


def outcomes(
    resolution: str, collisions: str, prune: bool = False
) -> tuple[str, list[ReachOutcome]]:
    """The targets' digest and the physical outcomes of the noiseless right arm."""
    body = Body(
        BodyConfig(
            resolution=resolution,  # type: ignore[arg-type]
            actuated=("right",),
            collisions=collisions,  # type: ignore[arg-type]
            motor_noise=0.0,
            prune=prune,
        )
    )
    qs = reference_targets(body)
    return digest(qs), [body.reach(q, mode="physical") for q in qs]


def summary(found: list[ReachOutcome]) -> dict:
    """The recorded form of a list of outcomes."""
    final_q = np.array([o.final_q for o in found], dtype=np.float64)
    return {
        "part_taxel": [[o.part, o.taxel] for o in found],
        "activated": [{k: list(v) for k, v in o.activated.items()} for o in found],
        "final_q_sha256": hashlib.sha256(final_q.tobytes()).hexdigest(),
    }


def main() -> None:
    """Compare (or with ``--record`` write) the outcomes and print the figures."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--record", action="store_true")
    parser.add_argument("--source", default=None, help="commit of the source recorded (--record)")
    parser.add_argument(
        "--prune",
        action="store_true",
        help="the task's pruned model against the same files",
    )
    args = parser.parse_args()
    if args.record and args.prune:
        raise SystemExit("--record writes the full model's reference; drop --prune.")
    result: dict[str, float | bool] = {}
    recorded: dict = {"collisions": "hand", "outcomes": {}}
    hand = {} if args.record else json.loads(HAND_REFERENCE.read_text())["outcomes"]
    every = json.loads(ALL_REFERENCE.read_text())["outcomes"]
    for resolution in ("low", "high"):
        targets, found = outcomes(resolution, "hand", args.prune)
        now = summary(found)
        recorded["outcomes"][resolution] = {"targets_sha256": targets, **now}
        if not args.record:
            ref = hand[resolution]
            if ref["targets_sha256"] != targets:
                raise SystemExit(f"The reference targets changed; see {HAND_REFERENCE}.")
            same = [
                a == b and x == y
                for a, b, x, y in zip(
                    now["part_taxel"],
                    ref["part_taxel"],
                    now["activated"],
                    ref["activated"],
                    strict=True,
                )
            ]
            result[f"hand_{resolution}"] = float(np.mean(same))
            result[f"final_q_identical_{resolution}"] = (
                now["final_q_sha256"] == ref["final_q_sha256"]
            )
        targets, found = outcomes(resolution, "all", args.prune)
        if every[resolution]["targets_sha256"] != targets:
            raise SystemExit(f"The reference targets changed; see {ALL_REFERENCE}.")
        pairs = zip(
            [[o.part, o.taxel] for o in found], every[resolution]["part_taxel"], strict=True
        )
        result[f"all_{resolution}"] = float(np.mean([a == b for a, b in pairs]))
    if args.record:
        import mujoco

        recorded["mujoco"], recorded["source_commit"] = mujoco.__version__, args.source
        HAND_REFERENCE.write_text(json.dumps(recorded, separators=(",", ":")) + "\n")
        print(HAND_REFERENCE)
    else:
        for resolution in ("low", "high"):
            print(
                f"{resolution}-res, 1000 targets, physical, no noise: hand rule "
                f"{100 * result[f'hand_{resolution}']:.1f} % same touch and activated taxels "
                f"(final postures bit-identical: {result[f'final_q_identical_{resolution}']}); "
                f"all rule {100 * result[f'all_{resolution}']:.1f} % same touch"
            )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
