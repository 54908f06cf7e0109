"""The paper's findings as data: each rule's id, claim, statistic and test (``RULES``)."""

from __future__ import annotations

from .compare import Rule

__all__ = ["RULES", "OUTER_FRACTION"]

#: A test taxel is on the side ("outer column") when its |u| is at least this fraction of the
#: largest |u| of the part's test taxels.
OUTER_FRACTION = 2 / 3

#: The paper's findings as data (id -> rule).
RULES: dict[str, Rule] = {
    r.id: r
    for r in (
        Rule(
            "rmb-few-touches",
            "RMB generates almost no touches",
            "paper",
            "effect",
            "RMB touches per 100 movements (or iterations)",
            "RMB's mean number of touching movements per 100 movements (per 100 iterations on "
            "the iterations basis) is below 10; one-sample t-test against 10.",
            threshold=10.0,
        ),
        Rule(
            "goal-more-touches",
            "Goal babbling touches far more than RMB",
            "paper",
            "effect",
            "smallest ratio of a goal-babbling strategy's mean touches to RMB's",
            "Every goal-babbling strategy without DO (RGB, DGB, SAGG-RIAC) makes more touching "
            "movements in total than RMB; p = the largest of the one-sided Welch t-tests "
            "(each strategy against RMB; an intersection-union test).",
        ),
        Rule(
            "dgb-most-taxels",
            "DGB reaches the most taxels (best coverage)",
            "paper",
            "effect",
            "best DGB minus best other strategy, test taxels reached exactly",
            "Among the strategies without DO, the best DGB variant reaches more test taxels "
            "exactly (by each target's best try) than the best other strategy; one-sided Welch "
            "t-test.",
        ),
        Rule(
            "dgb-lowest-mre-high-res",
            "DGB lowers the MRE most on high-res skin",
            "paper",
            "effect",
            "best DGB minus best other strategy, final MRE (cm)",
            "On high-res skin, among the strategies without DO, the best DGB variant has a lower "
            "mean MRE than the best other strategy; one-sided Welch t-test.",
        ),
        Rule(
            "do-no-clear-gain",
            "DO brings no clear gain",
            "paper",
            "absence",
            "X + DO minus X, test taxels reached exactly",
            "X + DO against the same strategy X without DO: a clear gain is significantly more "
            "test taxels reached exactly or a significantly lower MRE (one-sided Welch t-tests; "
            "p = twice the smaller, Bonferroni over the two measures); the finding holds unless "
            "the gain is significant.",
        ),
        Rule(
            "head-better-than-torso",
            "Reaching the head works better than the torso",
            "paper",
            "effect",
            "head minus torso exact rate",
            "Per strategy (motor babbling left out: it reaches almost nothing) and resolution, the exact rate (the fraction of evaluation tries that "
            "touch the target taxel itself) is higher on the head than on the torso; one-sided "
            "Welch t-test. (MRE in cm is not compared across parts: their projections differ in "
            "scale.)",
        ),
        Rule(
            "sides-hardest",
            "The hardest taxels are on the sides of the torso",
            "paper",
            "effect",
            "Spearman rho of a taxel's exact rate against its |u|",
            "Per torso setting, pooled over every strategy but motor babbling: each test taxel's "
            "exact rate over all trials and tries falls with its lateral position |u| (Spearman "
            "rho < 0, one-sided); the outer columns are the taxels with |u| >= 2/3 of the largest. "
            "Taxels the shipped reachability table marks never touched (taxels.csv reachable = "
            "false: no posture at rest and no movement of a large noisy search touched them; "
            "benchmarks/reachability.py) are left out and listed: a geometric impossibility is "
            "not a learning difficulty.",
        ),
        Rule(
            "mre-rmb-do-highest",
            "RMB and DGB + DO have the highest MRE",
            "paper",
            "effect",
            "lower of RMB's and DGB + DO's mean final MRE minus the highest other (cm)",
            "Per setting, RMB and DGB + DO (those of the two that ran) each have a higher mean "
            "MRE than every other strategy; p = the largest of the one-sided Welch t-tests "
            "(each of them against each other strategy; an intersection-union test).",
        ),
        Rule(
            "mre-others-similar",
            "The other strategies' MRE are similar",
            "paper",
            "absence",
            "largest minus smallest mean final MRE of the others (cm)",
            "Per setting, the strategies other than RMB and DGB + DO (RGB, DGB 15x15, DGB 32x32, "
            "RGB + DO): a clear difference is a significant two-sided Welch t-test between any "
            "two of them (p = the smallest, times the number of pairs: Bonferroni); the finding "
            "holds unless a difference is significant.",
        ),
        Rule(
            "mre-flat-over-time",
            "The MRE stays flat over time",
            "paper",
            "absence",
            "mean change of a trial's MRE from its first to its last checkpoint (cm)",
            "Per setting and strategy (motor babbling left out: it reaches almost nothing; DGB on "
            "high-res skin left out: the paper says its MRE falls), each trial's MRE at its last "
            "checkpoint minus at its first checkpoint where it reached something: a clear change "
            "is a significant two-sided one-sample t-test of the changes against 0; the finding "
            "holds unless the change is significant. Checked on the iterations basis only: a "
            "trend within one experiment does not depend on the basis.",
        ),
        Rule(
            "dgb-mre-falls-high-res",
            "On high-res skin DGB's MRE falls clearly",
            "paper",
            "effect",
            "mean change of a trial's MRE from its first to its last checkpoint (cm)",
            "Per high-res setting and DGB variant (without DO), each trial's MRE at its last "
            "checkpoint minus at its first checkpoint where it reached something is below 0; "
            "one-sided one-sample t-test. Checked on the iterations basis only.",
        ),
    )
}
