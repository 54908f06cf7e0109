"""The paper's learners on the iCub tasks, from Python, through the agent API a trial uses.

Usage: nice -n 19 python benchmarks/icub_learners.py [--iterations 600] [--seed 0]
       [--strategies rgb dgb-15x15] [--parts torso forearm]

For each iCub task (``simulation.icub_task.make_icub_task``: physical mode, motor noise 0.01 rad)
and strategy preset, one trial seeded as ``experiments.trial.run_trial`` seeds one (a
``SeedSequence`` split into the agent's, the environment's and the evaluation's generators):
``exploration.Agent(env, get_strategy(name), rng=...)`` runs ``--iterations`` iterations, then
``experiments.evaluation.evaluate_test_taxels`` reaches every test taxel once with the inverse
model, on a view of the task with its own noise generator. Printed per run: the touches during
learning, the test taxels reached exactly (of those the shipped reachability table counts
reachable, and of all), the mean reaching error (mm) and the seconds.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from selftouch.experiments.evaluation import evaluate_test_taxels
from selftouch.exploration import Agent, get_strategy
from selftouch.simulation.icub_reachability import icub_table_reachable
from selftouch.simulation.icub_task import make_icub_task


def run(part: str, strategy: str, iterations: int, seed: int) -> dict[str, object]:
    """One trial's figures."""
    agent_seed, env_seed, eval_env_seed = np.random.SeedSequence(seed).spawn(3)
    start = time.perf_counter()
    env = make_icub_task(part=part, rng=np.random.default_rng(env_seed))
    agent = Agent(env, get_strategy(strategy), rng=np.random.default_rng(agent_seed))
    agent.run(iterations)
    test = evaluate_test_taxels(agent, env.with_rng(np.random.default_rng(eval_env_seed)))
    reachable = icub_table_reachable(part, env.version)
    targets = test.targets
    exact = test.reached == targets
    known = None if reachable is None else np.array([reachable[t] for t in targets])
    return {
        "part": part,
        "strategy": strategy,
        "touches": f"{agent.touches}/{agent.movements}",
        "exact": f"{int(exact.sum())}/{len(targets)}",
        "exact of reachable": "?"
        if known is None
        else f"{int(exact[known].sum())}/{int(known.sum())}",
        "unreached": test.unreached,
        "mre mm": round(test.mre_m * 1000, 1),
        "seconds": round(time.perf_counter() - start, 1),
    }


def main() -> None:
    """Print one line per (part, strategy)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=600)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--strategies", nargs="+", default=["rgb", "dgb-15x15"])
    parser.add_argument("--parts", nargs="+", default=["torso", "forearm"])
    args = parser.parse_args()
    for part in args.parts:
        for strategy in args.strategies:
            print(run(part, strategy, args.iterations, args.seed), flush=True)


if __name__ == "__main__":
    main()
