"""harness.highest, the search every 'highest' experiment runs (step, ledge, the lowest stage one robot
fails): a coarse grid, then bisection above the highest success, so one failing low value cannot end it."""

from flipwalker.experiments.harness import Search, highest


class Try:
    def __init__(self, climbed):
        self.climbed = climbed


def search(climbs, lo=0.01, hi=0.3, scan=0.01, resolution=0.001, patience=2):
    return highest(lambda x: Try(climbs(x)), lo, hi, scan, resolution, patience)


def test_a_failing_low_value_does_not_end_the_search():
    found = search(lambda x: 0.015 < x < 0.0975)  # fails 10 mm, climbs 20-97 mm
    assert isinstance(found, Search)
    assert 0.0965 <= found.best[0] < 0.0975 <= found.failed[0] <= found.best[0] + 0.001 + 1e-9
    tried = sorted(x for x, _ in found.tried)
    assert tried[0] == 0.01 and not dict(found.tried)[0.01].climbed  # the low failure is listed...
    assert round(max(tried), 6) == 0.11  # ...and the grid went two values past the highest success


def test_the_scan_goes_to_the_top_while_nothing_has_climbed_and_reports_the_lowest_failure():
    found = search(lambda x: False, hi=0.05)
    assert found.best is None and found.failed[0] == 0.01
    assert len(found.tried) == 5  # 10, 20, 30, 40, 50 mm: nothing skipped


def test_a_window_between_two_successes_is_stepped_over_and_bisection_starts_at_the_highest():
    found = search(lambda x: x < 0.035 or 0.045 < x < 0.0705)  # a window at 40 mm
    assert 0.07 - 1e-9 <= found.best[0] < 0.0705 <= found.failed[0] < 0.0715
    assert not dict(found.tried)[0.04].climbed


def test_everything_climbed_up_to_the_top_is_a_best_without_a_failure():
    found = search(lambda x: True, hi=0.03)
    assert round(found.best[0], 6) == 0.03 and found.failed is None and len(found.tried) == 3


def test_the_grid_never_passes_the_top_by_a_rounding():
    found = search(lambda x: False, lo=0.1, hi=0.3, scan=0.01)  # 0.1 + 20 x 0.01 is 0.30000000000000004
    assert max(x for x, _ in found.tried) == 0.3 and len(found.tried) == 21
