"""The learners' settings: the book's stated ones and the unstated choices, fixed once.

Plain data, no Numba: registering the solvers, validating a claim or listing the choices
in a warm `audit verify` never imports the compiled learners. The stated settings are
Example 6.6's (epsilon 0.1, alpha 0.5, gamma 1, 500 episodes); every value the book leaves
open is a `Choice` here, with its reason, and the report lists them.
"""

from __future__ import annotations

from audit.plugins import Choice

__all__ = [
    "ASYMPTOTIC_RUNS",
    "CHOICES",
    "DECAY_EPISODES",
    "DECAY_SCHEDULES",
    "DEFAULTS",
    "METHODS",
    "RUNS",
    "SMOOTHING",
    "TIE_BREAKS",
    "choices",
]

#: The three TD control methods of Chapter 6, by solver-facing name.
METHODS: tuple[str, ...] = ("sarsa", "q_learning", "expected_sarsa")
TIE_BREAKS: tuple[str, ...] = ("random", "first")
DECAY_SCHEDULES: tuple[str, ...] = ("linear", "inverse")

#: Seeds (independent runs) every sb- claim averages over; a test checks the claim files.
RUNS = 50
#: Seeds of the Figure 6.3 asymptotic claim (100 000 episodes each; Sarsa at alpha 1 is slow).
ASYMPTOTIC_RUNS = 3
#: Episodes the decay claim trains ("asymptotically"); a test checks its claim file.
DECAY_EPISODES = 5000
#: Episodes of the moving average the learning-curve figure draws (figure only).
SMOOTHING = 10

# Every solver parameter's default: the book's stated settings, then the choices in force.
DEFAULTS: dict[str, object] = {
    "episodes": 500,  # the x axis of Example 6.6's graph
    "alpha": 0.5,  # unstated in Example 6.6 (a Choice); Figure 6.3 varies it
    "epsilon": 0.1,  # Example 6.6
    "gamma": 1.0,  # "a standard undiscounted, episodic task"
    "q_init": 0.0,
    "tie_break": "random",
    "epsilon_decay": False,
    "decay_schedule": "linear",
    "window": 100,
    "max_steps": 100_000,
}

CHOICES: tuple[Choice, ...] = (
    Choice(
        "alpha", DEFAULTS["alpha"],
        "Example 6.6 states epsilon = 0.1 only; its graph's step size is unstated. 0.5 is "
        "the step size issue 17 prescribes and the one commonly used to redraw the graph.",
        (0.1,),
    ),
    Choice(
        "q_init", DEFAULTS["q_init"],
        "Unstated in Example 6.6; Chapter 6's algorithm boxes say 'initialize Q(s, a) "
        "arbitrarily ... except Q(terminal, ·) = 0' and zero is the usual arbitrary value. "
        "With rewards of -1 per step it is optimistic, which drives early exploration.",
        (-10.0,),
    ),
    Choice(
        "tie_break", DEFAULTS["tie_break"],
        "Unstated: greedy ties are broken uniformly at random (the book's Chapter 2 "
        "'ties broken randomly'); with zero initial values every action ties at first, and "
        "first-index tie-breaking would push every early episode up and left.",
        ("first",),
    ),
    Choice(
        "window", DEFAULTS["window"],
        "Unstated which episodes 'the right of the plot' is: the online performance claims "
        "average the sum of rewards over the last 100 of the 500 episodes, where the graph's "
        "curves are flat.",
        (50, 200),
    ),
    Choice(
        "decay_schedule", DEFAULTS["decay_schedule"],
        "Unstated how epsilon 'were gradually reduced': linearly from 0.1 to 0 over the "
        "run's episodes (the decay claim sets epsilon_decay), so the last episodes are "
        "greedy; the alternative is GLIE's epsilon / k in episode k.",
        ("inverse",),
    ),
    Choice(
        "max_steps", DEFAULTS["max_steps"],
        "The book caps no episode; this safety cap never binds in the runs audited (the "
        "'truncated' metric counts cut episodes, and every claim run has none).",
    ),
    Choice(
        "runs", RUNS,
        "Example 6.6's graph does not say how many runs its curves average (Figure 6.3 uses 10 to "
        "50 000); every sb- claim runs 50 seeds, enough for the comparisons' intervals and "
        "within the cold-run budget.",
    ),
    Choice(
        "curve.smoothing", SMOOTHING,
        "Unstated smoothing of 'sum of rewards during episode': each run's curve is "
        "smoothed by a moving average over 10 successive episodes, then the figure draws "
        "per episode the median over seeds and its 25-75 % band; the claims use "
        "unsmoothed per-run means.",
    ),
    Choice(
        "figure_6_3.runs", "50 interim / 3 asymptotic",
        "Figure 6.3 averages 50 000 runs (interim: the first 100 episodes) and 10 runs "
        "(asymptotic: 100 000 episodes); the audit runs 50 and 3, at the book's episode "
        "counts, to stay within the cold-run budget; the intervals shown say how precise "
        "that is.",
    ),
    Choice(
        "decay.episodes", DECAY_EPISODES,
        "'Asymptotically' names no budget: the decay claim trains 5 000 episodes, ten "
        "times the graph's, with epsilon decaying linearly to 0 over them.",
    ),
)


def choices() -> list[Choice]:
    """Return the cliff-walking domain's unstated choices in force."""
    return list(CHOICES)
