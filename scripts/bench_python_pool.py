#!/usr/bin/env python3
"""Peer baseline for scripts/bench_dispatch.sh: the same null job (sum of 8 genes)
dispatched through Python's multiprocessing.Pool, standard library only.

Prints, like bench_pool dispatch: the per-job cost with many jobs in flight
(batch wall time / jobs; chunksize 1 so every job is a separate dispatch, as in
the iceoryx2 pool; and Python's default chunking for reference), median and
p99 over the repetitions, and the latency of a one-job round trip
(apply_async().get()), median and p99.

usage: bench_python_pool.py [--workers 2] [--jobs 20000] [--reps 15] [--round-trips 5000]
"""

import argparse
import multiprocessing as mp
import time


def null_job(genes):
    return sum(genes)


def percentile(sorted_values, p):
    i = round((len(sorted_values) - 1) * p)
    return sorted_values[min(i, len(sorted_values) - 1)]


def median_p99_us(samples):
    s = sorted(samples)
    return percentile(s, 0.5) * 1e6, percentile(s, 0.99) * 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=20000)
    ap.add_argument("--reps", type=int, default=15)
    ap.add_argument("--round-trips", type=int, default=5000)
    a = ap.parse_args()
    batch = [[((i * 31 + g * 7) % 101) / 100.0 for g in range(8)] for i in range(a.jobs)]
    print(f"python multiprocessing.Pool: {a.workers} workers, {a.jobs} jobs x {a.reps} batches, "
          f"{a.round_trips} single-job round trips")
    with mp.Pool(a.workers) as pool:
        pool.map(null_job, batch[:1000], chunksize=1)  # warm-up
        per_job_1 = []
        for _ in range(a.reps):
            t = time.perf_counter()
            pool.map(null_job, batch, chunksize=1)
            per_job_1.append((time.perf_counter() - t) / a.jobs)
        per_job_auto = []
        for _ in range(a.reps):
            t = time.perf_counter()
            pool.map(null_job, batch)
            per_job_auto.append((time.perf_counter() - t) / a.jobs)
        rtt = []
        one = batch[0]
        for _ in range(a.round_trips):
            t = time.perf_counter()
            pool.apply_async(null_job, (one,)).get()
            rtt.append(time.perf_counter() - t)
    print(f"{'':<44} {'median [us]':>12} {'p99 [us]':>12}")
    for name, samples in [
        ("python pool.map chunksize=1: per job", per_job_1),
        ("python pool.map default chunks: per job", per_job_auto),
        ("python apply_async one-job round trip", rtt),
    ]:
        m, p = median_p99_us(samples)
        print(f"{name:<44} {m:>12.2f} {p:>12.2f}")


if __name__ == "__main__":
    main()
