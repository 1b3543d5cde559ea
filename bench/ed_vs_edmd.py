#!/usr/bin/env python3
"""Collision rate of vibrobed's ED engine against l09rin/EDMD on the same disk gas.

The system: N = 10^4 elastic monodisperse hard disks (--n: 10^3, 10^5 or 10^6 instead),
area fraction 0.5, periodic square, no gravity (vibrobed: bench_ed's BM_EdDiskGasN10000 or
BM_EdDiskGasLargeN/N; EDMD: Cylinder2D/harddisks.c with a random start and
Maxwell-Boltzmann velocities). Both rates are collisions per second of
CPU time of the process (user + system), measured after a warm-up, so the comparison is
not skewed by other jobs on a shared machine; the two programs are run alternately.

    bench/ed_vs_edmd.py --peer PATH_TO_EDMD_CHECKOUT [--bench build/bench/bench_ed]
                        [--n 10000] [--reps 3] [--peer-time T] [--work DIR]

PATH_TO_EDMD_CHECKOUT is a checkout of https://github.com/l09rin/EDMD (or its Cylinder2D
folder). The peer is compiled into a scratch folder (--work, default a temporary one)
with the flags of its own Makefile (gcc -Wall -Ofast -funroll-loops -march=native);
nothing is written into the checkout. Prints each run's rate, the best rate of each
program and the ratio vibrobed / EDMD.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

PEER_SOURCES = ["harddisks.c", "harddisks.h", "mystring.c", "mt19937ar.c"]
PEER_FLAGS = ["-Wall", "-Ofast", "-funroll-loops", "-march=native"]


def peer_dir(path):
    for d in (path, os.path.join(path, "Cylinder2D")):
        if os.path.isfile(os.path.join(d, "harddisks.c")):
            return d
    sys.exit(f"--peer {path}: no harddisks.c there or in its Cylinder2D folder")


def build_peer(src, work):
    build = os.path.join(work, "peer")
    os.makedirs(build, exist_ok=True)
    for f in PEER_SOURCES:
        shutil.copy(os.path.join(src, f), build)
    exe = os.path.join(build, "mdhdd")
    cmd = ["gcc", *PEER_FLAGS, "harddisks.c", "-o", exe, "-lm"]
    subprocess.run(cmd, cwd=build, check=True, stdout=subprocess.DEVNULL)
    return exe


def cpu_seconds(pid):
    """User + system CPU time [s] of a running process (Linux /proc)."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    ticks = int(fields[11]) + int(fields[12])  # utime, stime
    return ticks / os.sysconf("SC_CLK_TCK")


def run_peer(exe, work, sim_time, writes, seed, n):
    run = tempfile.mkdtemp(prefix="run-", dir=work)
    with open(os.path.join(run, "in.dat"), "w") as f:
        f.write(
            f"N_particles {n}\n"
            "area_fraction 0.5\n"
            "initial_configuration random\n"
            f"time {sim_time}\n"
            f"write_interval {sim_time / writes}\n"
            f"snapshots {10 * sim_time}\n"
            f"seed {seed}\n"
        )
    # Line-buffered output, so each "Simtime" line is read as soon as it is written and
    # the process's CPU time is sampled at that moment.
    proc = subprocess.Popen(
        ["stdbuf", "-oL", exe, "in.dat"], cwd=run, stdout=subprocess.PIPE, text=True
    )
    samples = []  # (collisions, cpu seconds)
    pid = proc.pid
    for line in proc.stdout:
        if line.startswith("Simtime:"):
            coll = int(line.split("Collisions:")[1].split(",")[0])
            try:
                # stdbuf execs the peer, so pid is the peer itself.
                samples.append((coll, cpu_seconds(pid)))
            except FileNotFoundError:
                break
    proc.wait()
    shutil.rmtree(run, ignore_errors=True)
    if proc.returncode != 0 or len(samples) < 3:
        sys.exit(f"EDMD run failed (exit {proc.returncode}, {len(samples)} samples)")
    # The first interval is the warm-up (the random start relaxes); rate over the rest.
    (c0, t0), (c1, t1) = samples[1], samples[-1]
    return (c1 - c0) / (t1 - t0)


def run_vibrobed(bench, n):
    name = "BM_EdDiskGasN10000" if n == 10000 else f"BM_EdDiskGasLargeN/{n}"
    out = subprocess.run(
        [bench, f"--benchmark_filter=^{name}/", "--benchmark_format=json"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    data = json.loads(out)
    # Google Benchmark divides rate counters by the CPU time of the timed loop.
    return data["benchmarks"][0]["collisions/s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--peer", required=True, help="checkout of l09rin/EDMD")
    ap.add_argument("--bench", default="build/bench/bench_ed", help="vibrobed's bench_ed")
    ap.add_argument("--reps", type=int, default=3, help="alternated runs of each")
    ap.add_argument("--n", type=int, default=10000, choices=[1000, 10000, 100000, 1000000],
                    help="disks (vibrobed: BM_EdDiskGasN10000 or BM_EdDiskGasLargeN/N)")
    ap.add_argument("--peer-time", type=float,
                    help="simulated time of each EDMD run (its units; about 3.5 collisions per "
                         "disk and unit; default 150 for 10^4 disks, scaled by 10^4 / N)")
    ap.add_argument("--work", help="scratch folder for the peer's build and runs")
    a = ap.parse_args()

    work = a.work or tempfile.mkdtemp(prefix="edmd-peer-")
    os.makedirs(work, exist_ok=True)
    exe = build_peer(peer_dir(a.peer), work)
    peer_time = a.peer_time if a.peer_time else 150.0 * 1e4 / a.n
    peer, ours = [], []
    for k in range(a.reps):
        peer.append(run_peer(exe, work, peer_time, 10, 12345 + k, a.n))
        ours.append(run_vibrobed(a.bench, a.n))
        print(f"run {k + 1}: EDMD {peer[-1] / 1e6:.3f} M collisions/s, "
              f"vibrobed {ours[-1] / 1e6:.3f} M collisions/s", flush=True)
    bp, bo = max(peer), max(ours)
    print(f"best: EDMD {bp / 1e6:.3f} M/s, vibrobed {bo / 1e6:.3f} M/s, "
          f"ratio vibrobed/EDMD {bo / bp:.2f}")
    if not a.work:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
