"""One of our LeafSystems driven alone, as in a unit test: the StepAdjuster with a fixed measured
DCM, 0 to 30 cm beside the reference in a left single support; prints and plots how far it
moves the next footstep (32) and the clamp of the reach limits.

    python examples/step_adjuster_alone.py [--out step_adjuster_alone.png]
"""

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dcm_drake import FootstepLimits, GaitTiming, plan_walk  # noqa: E402
from dcm_drake.systems.step_adjuster import StepAdjuster  # noqa: E402


def adjustment(plan, t, dcm_error):
    """The StepAdjuster's ``dv_adj`` one tick after time ``t`` with the DCM ``dcm_error`` off the reference."""
    adjuster = StepAdjuster(plan, FootstepLimits(), period=1e-3)
    context = adjuster.CreateDefaultContext()
    context.SetTime(t)
    adjuster.GetInputPort("dcm").FixValue(context, plan.trajectory.dcm(t) + dcm_error)
    context.SetDiscreteState(adjuster.EvalUniquePeriodicDiscreteUpdate(context))  # one tick, as a simulator would
    return adjuster.GetOutputPort("dv_adj").Eval(context).copy()


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", default="step_adjuster_alone.png")
    args = parser.parse_args()

    plan = plan_walk(6, step_length=0.2, timing=GaitTiming(single_support_s=0.8, double_support_s=0.2))
    swing = next(p for p in plan.contact_schedule if p.swing_side == "left")
    t = 0.5 * (swing.start_s + swing.end_s)  # the middle of the first left swing
    errors = np.linspace(0.0, 0.3, 11)
    moves = np.array([adjustment(plan, t, [0.0, e, 0.0]) for e in errors])
    for e, dv in zip(errors, moves):
        print(f"DCM {e * 100:4.1f} cm to the left -> next footstep moved by ({dv[0] * 100:5.1f}, {dv[1] * 100:5.1f}) cm")
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(errors * 100, moves[:, 1] * 100, "o-", label="footstep moved, y")
    ax.set_xlabel("DCM error at mid-swing, y [cm]")
    ax.set_ylabel("adjustment dv_adj [cm]")
    ax.set_title("StepAdjuster alone, fixed inputs (flat where the reach limit clamps it)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
