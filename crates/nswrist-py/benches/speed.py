"""Speed of the Python package: median wall time and median process CPU time.

    python crates/nswrist-py/benches/speed.py target/release/nswrist

The last line is the CLI's `simulate --bench 21` median, for the 2x budget.
"""
import resource, statistics, subprocess, sys, time
import numpy as np
import nswrist

def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

def med(f, n):
    walls, cpus = [], []
    for _ in range(n):
        c, t = cpu(), time.perf_counter()
        f()
        walls.append(time.perf_counter() - t)
        cpus.append(cpu() - c)
    return statistics.median(walls), statistics.median(cpus)

rng = np.random.default_rng(1)
q = rng.uniform(-0.5, 0.5, size=(1_000_000, 3))
print("ik, 1e6 poses as one (1e6, 3) array: wall %.4f s, cpu %.4f s" % med(lambda: nswrist.ik(q), 21))
# Readings of an admissible motion (no spin about the base z axis): the robot-smc run's
# 20 s at 1 kHz, played forward and back to 1e6 samples.
run = nswrist.simulate("robot-smc")
d = np.column_stack([run.trace["d1"], run.trace["d2"]])
q0 = np.array([run.trace[k][0] for k in ("alpha", "beta", "gamma")])
reps = -(-1_000_000 // (len(d) - 1))
cycle = np.concatenate([d[1:], d[-2::-1]])
readings = np.tile(cycle, (reps // 2 + 1, 1))[:1_000_000]
print("Estimator.track, 1e6 samples: wall %.4f s, cpu %.4f s" % med(lambda: nswrist.Estimator(q0).track(readings), 7))
print("simulate('paper-smc'): wall %.4f s, cpu %.4f s" % med(lambda: nswrist.simulate("paper-smc"), 21))
if len(sys.argv) > 1:
    print(subprocess.run([sys.argv[1], "simulate", "--bench", "21"], capture_output=True, text=True).stdout.strip())
