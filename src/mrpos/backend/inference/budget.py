"""Time budgets of the speech models: what may still be asked of them for one command."""

from __future__ import annotations


class SecondOpinionGate:
    """Whether the second model's answer would come within the budget.

    What the second model costs depends on the machine's load and on the command, so it is
    predicted from what this command has cost so far: the second model took ``ratio`` times as
    long as everything before it (a running average of what was seen, one per kind of command:
    for a keyword it only reads, for places it also rescores). Measured on 2 cores with one busy,
    it took 1 to 2.4 times the first's time on places; a fixed "only before 0.5 s" let one command
    in twenty take 0.85-1.25 s.

    The budget is per place the pointer rested on: a command naming three places is three times
    as long to say and to read, and its user waits for three beacons (the paper's own pipeline
    took 2.1 s for three places against 1.2 s for one).
    """

    def __init__(self, budget_s: float, ratio: float = 1.5, weight: float = 0.3):
        self.budget_s, self.prior, self.weight = budget_s, ratio, weight
        self.ratios: dict[str, float] = {}

    def ratio(self, kind: str) -> float:
        return self.ratios.get(kind, self.prior)

    def allows(self, kind: str, elapsed_s: float, places: int = 1, lead_s: float = 0.0) -> bool:
        """``lead_s``: how long before the person starts to wait the command began (a draft,
        understood while the voice closes): the budget counts from when they do."""
        ratio = self.ratio(kind)
        if elapsed_s * (1.0 + ratio) <= self.budget_s * max(1, places) + lead_s:
            return True
        # A refusal teaches nothing about the cost, so one slow spell must not shut the second
        # model out for good: each refusal drifts the estimate back toward the prior.
        self.ratios[kind] = ratio + 0.1 * (self.prior - ratio)
        return False

    def observe(self, kind: str, before_s: float, cost_s: float) -> None:
        if before_s > 0:
            seen = min(max(cost_s / before_s, 0.2), 5.0)  # one stall is not the new normal
            ratio = self.ratio(kind)
            self.ratios[kind] = ratio + self.weight * (seen - ratio)


class Pace:
    """What one more item of some work (a text judged by a model) costs on this machine now.

    A running average of timed calls, so that a busy spell raises it within a command or two and
    a quiet one lowers it again; the prior holds until the first call is timed. How much the cost
    has varied is kept too (a running mean absolute deviation): the last work before a deadline is
    planned at the cost it may have, not only at its average, since a call that runs over cannot
    be taken back (with a core busy, one judging in twenty ran 20-100 ms past the deadline at the
    average alone).
    """

    def __init__(self, prior_s: float, weight: float = 0.3):
        self.prior_s, self.per_item_s, self.weight = prior_s, prior_s, weight
        self.spread_s = 0.0

    def observe(self, items: int, seconds: float) -> None:
        if items > 0:
            seen = min(seconds / items, 3.0 * self.per_item_s)  # one stall is not the new normal
            self.spread_s += self.weight * (abs(seen - self.per_item_s) - self.spread_s)
            self.per_item_s += self.weight * (seen - self.per_item_s)

    def affordable(self, items: int, left_s: float) -> int:
        """How many of ``items`` fit in ``left_s`` seconds, each at its average cost and its spread."""
        fit = max(0, min(items, int(left_s / (self.per_item_s + self.spread_s))))
        if fit < items:
            # Work left undone teaches nothing about its cost: drift back toward the prior, so
            # that one slow spell does not leave the work undone for good.
            self.per_item_s += 0.1 * (self.prior_s - self.per_item_s)
            self.spread_s *= 0.9
        return fit
