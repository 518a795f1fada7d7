"""Tables and the plot of scripts/robust_kick.sh, from its OUT_DIR."""
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out = Path(sys.argv[1])


def load(name):
    return json.loads((out / f"{name}.json").read_text())


def spread(report, i=0, standing=False):
    key = "standing" if standing else "all"
    return report["objectives"][i][key]


def row(label, r):
    q = spread(r)
    share = 100.0 * r["standing_share"]
    return (
        f"| {label} | {r['standing']} of {r['robots']} ({share:.1f} %) "
        f"| {q[0]:.3f} | {q[1]:.3f} | {q[2]:.3f} | {q[3]:.3f} | {q[4]:.3f} | {q[6]:.3f} |"
    )


header = (
    "| motion | standing | r min | r 5 % | r 25 % | r median | r 75 % | r max |\n"
    "|---|---|---|---|---|---|---|---|"
)
lines = ["## Held-out robots (seed 1000, 200 robots)", "", header]
for side, label in [("nominal", "evolved on the nominal robot"), ("k8", "evolved on K = 8 robots")]:
    lines.append(row(label, load(f"{side}-heldout")))
lines += ["", "## The training robots (seed 1, robots 0-7)", "", header]
for side, label in [("nominal", "evolved on the nominal robot"), ("k8", "evolved on K = 8 robots")]:
    lines.append(row(label, load(f"{side}-training")))
lines += ["", "## Shipped motions (seed 1000, 200 robots)", "", header.replace("r ", "objective 1 ")]
for m in ["kick", "kick_paper", "unlimited/kick_paper_best", "dance", "stand"]:
    lines.append(row(f"models/motions/{m}.toml", load(f"shipped-{m.split('/')[-1]}")))
nominal_runs = {}
for side in ["nominal", "k8"]:
    summary = json.loads((out / f"{side}.summary.json").read_text())
    nominal_runs[side] = summary
lines += [
    "",
    "## The runs",
    "",
    "| run | evaluations | robot simulations (at most) | best r (training aggregate) |",
    "|---|---|---|---|",
]
for side, k in [("nominal", 1), ("k8", 8)]:
    s = nominal_runs[side]
    lines.append(
        f"| {side} | {s['evaluations']} | {k * s['evaluations']} | {s['best']['ball_distance_m']:.3f} |"
    )
(out / "robots.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))

scales = [0, 0.5, 1, 1.5, 2, 3]
fig, (ax_r, ax_f) = plt.subplots(1, 2, figsize=(10, 4))
for side, label, colour in [("nominal", "evolved on the nominal robot", "tab:blue"), ("k8", "evolved on K = 8 robots", "tab:red")]:
    med, lo, hi, fell = [], [], [], []
    for s in scales:
        r = load(f"{side}-scale{s}" if s != 1 else f"{side}-heldout")
        q = spread(r)
        med.append(q[3])
        lo.append(q[2])
        hi.append(q[4])
        fell.append(100.0 * (1 - r["standing_share"]))
    ax_r.plot(scales, med, "o-", color=colour, label=label)
    ax_r.fill_between(scales, lo, hi, color=colour, alpha=0.2)
    ax_f.plot(scales, fell, "o-", color=colour, label=label)
ax_r.set_xlabel("perturbation (x the default ranges)")
ax_r.set_ylabel("ball distance r [m] (median, quartiles)")
ax_f.set_xlabel("perturbation (x the default ranges)")
ax_f.set_ylabel("robots that fell [%]")
ax_r.legend()
ax_f.legend()
ax_r.grid(alpha=0.3)
ax_f.grid(alpha=0.3)
fig.suptitle("Held-out robots (seed 1000; 200 at x1, 100 at the other sizes)")
fig.tight_layout()
fig.savefig(out / "robots_scale.png", dpi=110)
print(f"plot: {out / 'robots_scale.png'}")
