"""What the papers report for each built-in experiment, as data to re-draw beside our figures.

Facts only, in our words: the figures and numbers the papers give (Saunders, Nehaniv &
Dautenhahn 2006 for the Khepera; Billard 1999 for the Robota). Where a paper gives no number,
the entry says what it describes.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class PaperFacts:
    source: str
    figure: str  # what the paper's figure shows
    reports: tuple[tuple[str, str], ...]  # (what, what the paper reports)
    levels: dict[str, str] = field(default_factory=dict)  # a hierarchy the paper draws
    uses: dict[str, tuple[str, ...]] = field(default_factory=dict)


KHEPERA = "Saunders, Nehaniv & Dautenhahn (2006)"
ROBOTA = "Billard (1999)"
MOVES = ("forward", "backward", "turn_left", "turn_right")

PAPER: dict[str, PaperFacts] = {
    "scared-of-light": PaperFacts(
        KHEPERA, "Figure 4, upper part: the avoid task taught first, then scaffolding for "
        "when to move forward and when backward",
        (("teaching style", "an obstacle-avoidance task first, used by the behaviour"),
         ("outcome", "the robot moved forward with the light off, backward with it on, "
          "avoiding obstacles: successful (no figure given)"),
         ("teachers", "two people new to the system")),
        {"ScaredOfLight": "behaviour", "AvoidObstacles": "task"},
        {"ScaredOfLight": ("AvoidObstacles", "forward", "backward")}),
    "scared-of-light-flat": PaperFacts(
        KHEPERA, "Figure 4, lower part: no attempt to segment; every competence in one "
        "behaviour (the primitives under it are our reading of the text)",
        (("teaching style", "light response first, obstacle avoidance added to the same "
          "behaviour"),
         ("outcome", "successful, though further training may become harder this way")),
        {"ScaredOfLight": "behaviour"}, {"ScaredOfLight": MOVES}),
    "tidy-up": PaperFacts(
        KHEPERA, "Figure 5: the hierarchy after teaching plastic canisters into the basket "
        "(its boxes are not legible in our copy; the numbers below are from the text)",
        (("steps of the initial Tidy Up", "7"),
         ("scaffolding experiences per task", "up to 3"),
         ("moulding experiences per scaffold", "up to 15"),
         ("a dropped object", "handled by a negative example and the GripperOpenArmUp "
          "sequence"),
         ("outcome", "executed the behaviour successfully"))),
    "tidy-up-copper": PaperFacts(
        KHEPERA, "Figure 6: the Tidy Up hierarchy extended to put copper objects in the "
        "cupboard",
        (("new tasks", "1 (MoveToCupDropObject)"),
         ("negative examples", "2 (ignore the cupboard with plastic, the basket with "
          "copper)"),
         ("outcome", "plastic still to the basket, copper to the cupboard: successful"))),
    "robota-sequences": PaperFacts(
        ROBOTA, "Experiment 1: eight sequences of arm and head movements, each labelled by "
        "a key",
        (("sequences", "8, on the keyboard's keys"),
         ("trials to learn one", "1 to 3, depending on the precision of the movements"),
         ("time to teach all eight", "10 to 15 minutes"),
         ("retrieval", "complete success: each key brings back its sequence, in order, with "
          "its delays"))),
    "robota-sentences": PaperFacts(
        ROBOTA, "Experiment 2: proto-sentences of recorded words, retrieved by touch",
        (("examples", "\u201cyou touch foot left\u201d (four keys) for the left foot's "
          "switch; \u201cI move head right\u201d for the head turning right"),
         ("retrieval", "words come back in grammatical order"),
         ("words", "recorded in the loudspeaker's 2-second slots, one per key"))),
}


def facts_for(lesson: str | None) -> PaperFacts | None:
    return PAPER.get(lesson or "")
