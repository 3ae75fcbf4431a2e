#!/usr/bin/env python3
"""Tunes a hand-designed walking pattern for the symmetric Sine N2 controller; the tool that
produced deploy/gaits/forward-sine-n2.genome. Python 3 standard library only.

The pattern has 12 parameters (frequency, lateral sway, leg lift, stride, crouch, lean, arm
swing, ...) that design() writes as the 51 genes of deploy/setups/a1-sine-n2.pbtxt. A separable
CMA-ES searches them; every candidate is played by `evo-worker eval` as it is and as NOISY copies
with Gaussian noise on every gene (the same noise for all candidates of a generation), and scores
the mean distance, a fall or a stray from the line costing 1 m less the time it lasted. With
--suite it is played instead in --trials randomized worlds of that robustness suite (`evo-worker
robustness`, the same worlds for a whole generation), a trial that aborts costing 1 m, and
in the setup's own fixed world, each half of the score. A gait
that only walks on one exact trajectory scores badly, so what comes out does not hinge on the
last bit of a sine.

    deploy/gaits/tune_gait.py --worker build/bin/evo-worker --generations 60 --out walk.genome
"""
import argparse
import concurrent.futures
import json
import math
import os
import random
import subprocess
import tempfile

PI = math.pi
# Symmetric functions in gene order (`evo-worker genome --setup deploy/setups/a1-sine-n2.pbtxt`).
FUNCTIONS = ["shoulder_pitch", "shoulder_roll", "elbow", "hip_yaw", "hip_roll", "hip_pitch",
             "knee", "ankle_pitch", "ankle_roll", "waist"]
GENES_PER_FUNCTION = 5  # a0, a1, b1, a2, b2
PATTERN = ["frequency_hz", "sway", "ankle_sway", "lift", "lift_phase", "stride", "stride_phase",
           "crouch", "lean", "knee_bias", "arm_swing", "ankle_bias"]
START = [1.5, 0.15, 1.0, 0.4, 0.0, 0.2, PI / 2, 0.2, 0.0, 0.0, 0.0, 0.0]


def frequency_gene(hz, low=0.3, high=10.0):
    """Inverse of the controller's logarithmic frequency mapping (sine_controller.h)."""
    hz = min(max(hz, low * 1.01), high * 0.99)
    return math.log(hz / low) / math.log(high / low) * 2 * PI - PI


def sum_of_sines(terms):
    """sum of a*sin(t + phase) over terms, as one (amplitude, phase)."""
    x = sum(a * math.cos(p) for a, p in terms)
    y = sum(a * math.sin(p) for a, p in terms)
    return math.hypot(x, y), math.atan2(y, x)


def design(p):
    (hz, sway, ankle_sway, lift, lift_phase, stride, stride_phase, crouch, lean, knee_bias,
     arm_swing, ankle_bias) = p
    genes = [0.0] * (1 + GENES_PER_FUNCTION * len(FUNCTIONS))
    genes[0] = frequency_gene(hz)

    def put(function, a0, terms):
        i = 1 + FUNCTIONS.index(function) * GENES_PER_FUNCTION
        amplitude, phase = sum_of_sines(terms)
        genes[i:i + 3] = [a0, amplitude, (phase + PI) % (2 * PI) - PI]

    # Sign conventions of worker/models/bioloid.urdf: roll + = outwards, hip pitch - = leg
    # forwards, knee + = flexion, ankle pitch + = toes down. The right side plays the left's
    # function half a period later (eq. 4.6), so one set of terms makes both legs alternate.
    put("hip_roll", 0.0, [(sway, 0.0)])
    put("ankle_roll", 0.0, [(-sway * ankle_sway, 0.0)])           # keeps the sole level
    put("knee", 2 * crouch + knee_bias, [(lift, lift_phase)])
    put("hip_pitch", -crouch - lean, [(-lift / 2, lift_phase), (stride, stride_phase)])
    put("ankle_pitch", -crouch - knee_bias / 2 + ankle_bias,
        [(-lift / 2, lift_phase), (-stride, stride_phase)])
    put("shoulder_roll", 0.0, [(arm_swing, stride_phase)])
    return genes


def write_genome(path, genes, comment=""):
    with open(path, "w") as f:
        if comment:
            f.write("".join("# " + line + "\n" for line in comment.splitlines()))
        f.write("\n".join("%.17g" % g for g in genes) + "\n")


def play(args, genes, world_seed=None):
    """Score of one genome: with --suite the mean over `--trials` randomized worlds of
    `evo-worker robustness` (world_seed picks them, the same for a whole generation), a trial
    that aborts costing 1 m; without, one `evo-worker eval` episode."""
    fd, path = tempfile.mkstemp(suffix=".genome")
    os.close(fd)
    try:
        write_genome(path, genes)
        if args.suite:
            cmd = [args.worker, "robustness", "--setup", args.setup, "--set",
                   "task.episode_seconds=%g" % args.seconds, "--set", "seed=%d" % world_seed,
                   "--suite", args.suite, "--trials", str(args.trials), "--genome", path, "--json"]
        else:
            cmd = [args.worker, "eval", "--setup", args.setup, "--set",
                   "task.episode_seconds=%g" % args.seconds, "--genome", path, "--json"]
        out = subprocess.run(cmd, capture_output=True, text=True)
    finally:
        os.unlink(path)
    if out.returncode != 0:
        raise SystemExit("evo-worker failed: " + out.stderr.strip())
    r = json.loads(out.stdout)
    if args.suite:
        return sum(f - (1.0 if why else 0.0)
                   for f, why in zip(r["fitness"], r["abort_reasons"])) / len(r["fitness"])
    return r["fitness"] - (1.0 - 0.05 * r["sim_seconds"] if r["aborted"] else 0.0)


def play_both(args, genes, world_seed):
    """--suite: half the randomized worlds' mean, half the setup's own fixed world (the one
    the README command and the shipped-gait test play)."""
    suite = play(args, genes, world_seed)
    saved, args.suite = args.suite, None
    try:
        fixed = play(args, genes)
    finally:
        args.suite = saved
    return 0.5 * suite + 0.5 * fixed


def clamp(genes):
    return [max(-PI, min(PI, g)) for g in genes]


class SeparableCmaEs:
    """CMA-ES with a diagonal covariance (Ros & Hansen 2008): no linear algebra needed."""

    def __init__(self, mean, sigma, population, rng):
        n = self.n = len(mean)
        self.mean, self.sigma, self.lam, self.rng = list(mean), sigma, population, rng
        self.mu = population // 2
        w = [math.log(self.mu + 0.5) - math.log(i + 1) for i in range(self.mu)]
        self.w = [x / sum(w) for x in w]
        self.mueff = 1 / sum(x * x for x in self.w)
        self.cs = (self.mueff + 2) / (n + self.mueff + 5)
        self.ds = 1 + 2 * max(0, math.sqrt((self.mueff - 1) / (n + 1)) - 1) + self.cs
        self.cc = 4 / (n + 4)
        self.c1 = 2 / ((n + 1.3) ** 2 + self.mueff) * (n + 2) / 3
        self.cmu = min(1 - self.c1, 2 * (self.mueff - 2 + 1 / self.mueff) /
                       ((n + 2) ** 2 + self.mueff) * (n + 2) / 3)
        self.d = [1.0] * n
        self.ps = [0.0] * n
        self.pc = [0.0] * n
        self.chi_n = math.sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n))

    def ask(self):
        self.z = [[self.rng.gauss(0, 1) for _ in range(self.n)] for _ in range(self.lam)]
        return [[m + self.sigma * d * z for m, d, z in zip(self.mean, self.d, zs)] for zs in self.z]

    def tell(self, xs, scores):
        best = sorted(range(self.lam), key=lambda k: -scores[k])[:self.mu]
        zw = [sum(self.w[j] * self.z[best[j]][i] for j in range(self.mu)) for i in range(self.n)]
        self.mean = [sum(self.w[j] * xs[best[j]][i] for j in range(self.mu)) for i in range(self.n)]
        c = math.sqrt(self.cs * (2 - self.cs) * self.mueff)
        self.ps = [(1 - self.cs) * p + c * z for p, z in zip(self.ps, zw)]
        c = math.sqrt(self.cc * (2 - self.cc) * self.mueff)
        self.pc = [(1 - self.cc) * p + c * d * z for p, d, z in zip(self.pc, self.d, zw)]
        for i in range(self.n):
            rank_mu = sum(self.w[j] * (self.d[i] * self.z[best[j]][i]) ** 2 for j in range(self.mu))
            self.d[i] = math.sqrt((1 - self.c1 - self.cmu) * self.d[i] ** 2 +
                                  self.c1 * self.pc[i] ** 2 + self.cmu * rank_mu)
        norm = math.sqrt(sum(p * p for p in self.ps))
        self.sigma *= math.exp(self.cs / self.ds * (norm / self.chi_n - 1))


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worker", default=os.path.join(root, "build", "bin", "evo-worker"))
    ap.add_argument("--setup", default=os.path.join(root, "deploy", "setups", "a1-sine-n2.pbtxt"))
    ap.add_argument("--seconds", type=float, default=10, help="walking seconds per episode")
    ap.add_argument("--generations", type=int, default=60)
    ap.add_argument("--population", type=int, default=14)
    ap.add_argument("--sigma", type=float, default=0.1, help="initial step in pattern units")
    ap.add_argument("--noise", type=float, default=0.005, help="gene noise of the copies (rad)")
    ap.add_argument("--noisy", type=int, default=4, help="noisy copies per candidate")
    ap.add_argument("--start", help="JSON file with a 'pattern' list to start from")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--suite", help="robustness suite: score candidates in its randomized worlds "
                    "(evo-worker robustness) instead of gene-noise copies")
    ap.add_argument("--trials", type=int, default=6, help="worlds per candidate with --suite")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", required=True, help="genome file for the best pattern")
    args = ap.parse_args()

    start = json.load(open(args.start))["pattern"] if args.start else START
    rng = random.Random(args.seed)
    es = SeparableCmaEs(start, args.sigma, args.population, rng)
    pool = concurrent.futures.ThreadPoolExecutor(args.jobs)
    best_score, best = -math.inf, None
    for generation in range(args.generations):
        noise = [[args.noise * rng.gauss(0, 1) for _ in range(len(design(start)))]
                 for _ in range(args.noisy)]

        # Common random numbers: the whole generation meets the same worlds, new ones each
        # generation, and never the seed-1 worlds `robustness` reports on by default.
        world_seed = 1000 + args.seed * 100000 + generation

        def score(pattern):
            genes = design(pattern)
            if args.suite:
                return play_both(args, genes, world_seed)
            variants = [genes] + [clamp([g + e for g, e in zip(genes, n)]) for n in noise]
            return sum(play(args, v) for v in variants) / len(variants)

        xs = es.ask()
        scores = list(pool.map(score, xs))
        es.tell(xs, scores)
        k = max(range(len(xs)), key=lambda i: scores[i])
        if scores[k] > best_score:
            best_score, best = scores[k], xs[k]
            pattern = ", ".join("%s %.3f" % nv for nv in zip(PATTERN, best))
            write_genome(args.out, design(best), "tune_gait.py score %.3f m\npattern: %s"
                         % (best_score, pattern))
            with open(args.out + ".json", "w") as f:
                json.dump({"pattern": best, "score": best_score}, f)
        print("generation %d: best %.3f, this generation %.3f, sigma %.4f"
              % (generation, best_score, scores[k], es.sigma), flush=True)


if __name__ == "__main__":
    main()
