"""pymoo's NSGA-II with this project's NSGA-II settings, as external runs.

Usage: pymoo_nsga2.py OUT TASK GENES SEEDS POPULATION GENERATIONS
(run by scripts/benchmark_zdt.sh in the venv of scripts/pymoo_venv.sh).

TASK is zdt1, zdt2, zdt3, zdt4, zdt6 or dtlz2 (pymoo's own problem of that
name, GENES variables; DTLZ2 with 3 objectives). For every seed 1..SEEDS it
runs pymoo's NSGA-II, population POPULATION, the initial generation and
GENERATIONS more, with the operators and probabilities of this project's
NSGA-II defaults (coordinator/search/src/operators.rs): SBX with eta_c = 15,
crossover probability 0.9 per pair, each variable crossed with probability
0.5 and the children's values swapped with probability 0.5; polynomial
mutation with eta_m = 20 on every child, each variable with probability
1 / GENES; the binary tournament by (front rank, crowding distance);
eliminate_duplicates off. Each run goes into OUT/pymoo-nsga2-s<seed>/:

  evaluations.csv  every evaluation in order (generation, evaluation, status,
                   the objectives by this project's names f1, f2[, f3]);
                   `hoap-evo compare` scores it as it scores its own runs
  population.csv   the final population's objectives
  external.toml    what ran (algorithm "pymoo-nsga2", task, genes, seed,
                   population, generations, CPU and wall seconds of the run,
                   pymoo's version); written last, so a directory without it
                   is unfinished and is run again

A run whose external.toml exists with the same settings is kept as it is.
"""

import os
import sys
import time
import tomllib

import numpy as np
import pymoo
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.operators.sampling.rnd import FloatRandomSampling
from pymoo.optimize import minimize
from pymoo.problems import get_problem

TASKS = ("zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz2")
ALGORITHM = "pymoo-nsga2"


class Recorded(Problem):
    """`inner` (a pymoo problem), keeping every batch of objectives it evaluates."""

    def __init__(self, inner):
        super().__init__(n_var=inner.n_var, n_obj=inner.n_obj, xl=inner.xl, xu=inner.xu)
        self.inner = inner
        self.batches = []

    def _evaluate(self, x, out, *args, **kwargs):
        f = self.inner.evaluate(x, return_values_of=["F"])
        out["F"] = f
        self.batches.append(np.array(f, dtype=float))


def problem_of(task, genes):
    if task == "dtlz2":
        return get_problem("dtlz2", n_var=genes, n_obj=3)
    return get_problem(task, n_var=genes)


def settings(task, genes, seed, population, generations):
    """What external.toml holds of a run's settings (the [zdt] table apart)."""
    return {"algorithm": ALGORITHM, "task": task, "seed": seed, "population": population,
            "generations": generations, "zdt": {"genes": genes}}


def run(out, task, genes, seed, population, generations):
    problem = Recorded(problem_of(task, genes))
    algorithm = NSGA2(
        pop_size=population,
        sampling=FloatRandomSampling(),
        crossover=SBX(prob=0.9, prob_var=0.5, eta=15, prob_exch=1.0, prob_bin=0.5),
        mutation=PM(prob=1.0, prob_var=1.0 / genes, eta=20),
        eliminate_duplicates=False,
    )
    # This project's tournament compares front ranks, then crowding distance
    # (pymoo's default compares the two by Pareto dominance first).
    algorithm.tournament_type = "comp_by_rank_and_crowding"
    wall0, cpu0 = time.perf_counter(), time.process_time()
    # pymoo counts the initial population as its generation 1.
    result = minimize(problem, algorithm, ("n_gen", generations + 1), seed=seed, verbose=False)
    cpu_s, wall_s = time.process_time() - cpu0, time.perf_counter() - wall0
    batches = problem.batches
    if len(batches) != generations + 1 or any(len(b) != population for b in batches):
        sizes = [len(b) for b in batches]
        raise SystemExit(f"{task} seed {seed}: expected {generations + 1} batches of "
                         f"{population} evaluations, pymoo made {sizes}")
    names = [f"f{k + 1}" for k in range(problem.n_obj)]
    dir_ = os.path.join(out, f"{ALGORITHM}-s{seed}")
    os.makedirs(dir_, exist_ok=True)
    marker = os.path.join(dir_, "external.toml")
    if os.path.exists(marker):
        os.remove(marker)
    with open(os.path.join(dir_, "evaluations.csv"), "w") as f:
        f.write("generation,evaluation,status," + ",".join(names) + "\n")
        e = 0
        for g, batch in enumerate(batches):
            for row in batch:
                f.write(f"{g},{e},ok," + ",".join(repr(float(v)) for v in row) + "\n")
                e += 1
    with open(os.path.join(dir_, "population.csv"), "w") as f:
        f.write(",".join(names) + "\n")
        for row in result.pop.get("F"):
            f.write(",".join(repr(float(v)) for v in row) + "\n")
    with open(marker + ".tmp", "w") as f:
        f.write("# pymoo's NSGA-II, written by scripts/pymoo_nsga2.py\n")
        f.write(f'algorithm = "{ALGORITHM}"\ntask = "{task}"\nseed = {seed}\n')
        f.write(f"population = {population}\ngenerations = {generations}\n")
        f.write(f"cpu_s = {cpu_s!r}\nwall_s = {wall_s!r}\n")
        f.write(f'software = "pymoo {pymoo.__version__}, numpy {np.__version__}"\n')
        f.write(f"[zdt]\ngenes = {genes}\n")
    os.replace(marker + ".tmp", marker)
    return cpu_s, wall_s


def finished(out, task, genes, seed, population, generations):
    try:
        with open(os.path.join(out, f"{ALGORITHM}-s{seed}", "external.toml"), "rb") as f:
            held = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError):
        return False
    wanted = settings(task, genes, seed, population, generations)
    return all(held.get(k) == v for k, v in wanted.items())


def main(argv):
    if len(argv) != 7:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    out, task = argv[1], argv[2]
    if task not in TASKS:
        print(f"TASK {task!r}: not one of {', '.join(TASKS)}", file=sys.stderr)
        return 2
    try:
        genes, seeds, population, generations = (int(v) for v in argv[3:])
    except ValueError:
        print(f"GENES SEEDS POPULATION GENERATIONS must be integers: {argv[3:]}", file=sys.stderr)
        return 2
    if genes < 2 or seeds < 1 or population < 2 or population % 2 or generations < 1:
        print("need GENES >= 2, SEEDS >= 1, an even POPULATION >= 2, GENERATIONS >= 1",
              file=sys.stderr)
        return 2
    os.makedirs(out, exist_ok=True)
    total_cpu = 0.0
    for seed in range(1, seeds + 1):
        if finished(out, task, genes, seed, population, generations):
            print(f"{ALGORITHM} {task} seed {seed}/{seeds}: finished before, kept",
                  file=sys.stderr)
            continue
        cpu_s, wall_s = run(out, task, genes, seed, population, generations)
        total_cpu += cpu_s
        print(f"{ALGORITHM} {task} seed {seed}/{seeds}: {cpu_s:.2f} s CPU, {wall_s:.2f} s",
              file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
