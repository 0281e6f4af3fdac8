"""tools/evaluation/repeats.py: medians over repeats, failures, cell text."""

import math
import unittest

import synthetic  # noqa: F401  (puts tools/ on sys.path)
from evaluation import repeats


def rec(status="ok", rmse=None, start=None):
    summary = {} if start is None else {"start_s": start}
    return {"status": status, "summary": summary, "row": "off", "sequence": "s", "level": "high",
            "trajectory": {"ate": {"rmse": rmse}} if rmse is not None else None}


def rmse(r):
    return (r["trajectory"] or {}).get("ate", {}).get("rmse")


class RepeatsTest(unittest.TestCase):
    def test_median_counts_failures_as_worst(self):
        self.assertEqual(repeats.median([3.0, 1.0, 2.0]), 2.0)
        self.assertEqual(repeats.median([1.0, 2.0]), 1.5)
        self.assertEqual(repeats.median([1.0, math.inf, 2.0]), 2.0)
        self.assertTrue(math.isinf(repeats.median([1.0, math.inf])))
        self.assertTrue(math.isinf(repeats.median([1.0, math.inf, math.inf])))
        self.assertIsNone(repeats.median([]))

    def test_repeats_need_distinct_known_starts(self):
        self.assertTrue(repeats.are_repeats([rec(start=0), rec(start=0.05)]))
        self.assertFalse(repeats.are_repeats([rec(start=0), rec(start=0)]))
        self.assertFalse(repeats.are_repeats([rec(start=0), rec()]))
        self.assertFalse(repeats.are_repeats([rec(start=0)]))

    def test_cell_text(self):
        one = [rec(rmse=0.4321)]
        self.assertEqual(repeats.describe(one, rmse), "0.432")
        self.assertEqual(repeats.describe([rec("fail")], rmse), "fail")
        three = [rec(rmse=0.5, start=0), rec("fail", start=0.05), rec(rmse=0.2, start=0.1)]
        self.assertEqual(repeats.describe(three, rmse), "0.500 (0.200-0.500, 3 runs, 1 fail)")
        two_failed = three[:2] + [rec("fail", start=0.1)]
        self.assertEqual(repeats.describe(two_failed, rmse), "fail (0.500, 3 runs, 2 fail)")
        # figures that do not depend on the run succeeding
        value, finite, failed = repeats.cell_value(three, lambda r: 0.9, count_failures=False)
        self.assertEqual((value, finite, failed), (0.9, [0.9, 0.9, 0.9], 0))


if __name__ == "__main__":
    unittest.main()


class GeomeanColumnTest(unittest.TestCase):
    def test_level_geomean_of_ratios(self):
        from evaluation.cli import ratio_to_off_table

        def run(mode, seq, value, status="ok"):
            r = rec(status, value)
            r.update(mode=mode, row=mode, sequence=seq, level="high")
            return r
        records = [run("off", "a", 1.0), run("events", "a", 0.5),
                   run("off", "b", 1.0), run("events", "b", 2.0)]
        table = ratio_to_off_table(records)
        self.assertEqual(table.cells[("events", ("a", "high"))], "0.50")
        self.assertEqual(table.cells[("events", ("geomean", "high"))], "1.00")
        self.assertEqual(table.columns[-1], ("geomean", "high"))   # summary last
        records += [run("off", "c", 1.0), run("events", "c", None, "fail")]
        table = ratio_to_off_table(records)
        self.assertEqual(table.cells[("events", ("geomean", "high"))], "1.00 (1 of 3 fail or n/a)")


class RatioIntervalTest(unittest.TestCase):
    def test_interval_brackets_the_ratio_and_is_reproducible(self):
        den = [1.0, 0.4, 1.4, 0.7, 2.0]
        num = [0.3, 0.9, 0.5, 0.35, 0.6]
        lo, hi = repeats.ratio_interval([(num, den)])
        point = repeats.median(num) / repeats.median(den)
        self.assertLess(lo, point)
        self.assertGreater(hi, point)
        self.assertEqual(repeats.ratio_interval([(num, den)]), (lo, hi))
        # a wider level gives a wider interval
        lo99, hi99 = repeats.ratio_interval([(num, den)], level=0.99)
        self.assertLessEqual(lo99, lo)
        self.assertGreaterEqual(hi99, hi)

    def test_tight_runs_give_a_tight_interval(self):
        den = [1.0 + 0.01 * k for k in range(9)]
        num = [0.5 + 0.005 * k for k in range(9)]
        lo, hi = repeats.ratio_interval([(num, den)])
        self.assertGreater(lo, 0.45)
        self.assertLess(hi, 0.56)

    def test_same_runs_bracket_one(self):
        runs = [0.2, 1.4, 0.3, 0.9, 0.6, 1.1, 0.25]
        lo, hi = repeats.ratio_interval([(runs, list(runs))])
        self.assertLess(lo, 1.0)
        self.assertGreater(hi, 1.0)

    def test_geomean_over_sequences(self):
        # constant runs: every resample gives sqrt(0.5 * 2.0 / 4) = 0.5
        pairs = [([0.5] * 3, [1.0] * 3), ([2.0] * 4, [4.0] * 4), ([1.0] * 3, [4.0] * 3)]
        lo, hi = repeats.ratio_interval(pairs)
        expected = (0.5 * 0.5 * 0.25) ** (1 / 3)
        self.assertAlmostEqual(lo, expected, places=12)
        self.assertAlmostEqual(hi, expected, places=12)

    def test_failures_and_too_few_runs(self):
        self.assertIsNone(repeats.ratio_interval([([0.5, 0.6], [1.0, 1.1, 1.2])]))
        self.assertIsNone(repeats.ratio_interval([]))
        inf = math.inf
        lo, hi = repeats.ratio_interval([([inf, inf, inf], [1.0, 1.1, 1.2])])
        self.assertEqual((lo, hi), (inf, inf))
        self.assertEqual(repeats.interval_text((lo, hi)), " [fail-fail]")
        lo, hi = repeats.ratio_interval([([0.5, 0.6, 0.7], [inf, inf, inf])])
        self.assertEqual((lo, hi), (0.0, 0.0))
        lo, hi = repeats.ratio_interval([([0.5, 0.6, inf], [1.0, 1.0, 1.0])])
        self.assertEqual(repeats.interval_text((lo, hi)), " [0.50-fail]")
        self.assertEqual(repeats.interval_text(None), "")

    def test_ratio_table_shows_the_interval(self):
        from evaluation.cli import ratio_to_off_table

        def run(mode, seq, value, start):
            r = rec("ok", value, start)
            r.update(mode=mode, row=mode, sequence=seq, level="high")
            return r
        records = []
        for seq, (off, ev) in {"a": ([1.0, 1.2, 0.8], [0.5, 0.6, 0.4]),
                               "b": ([1.0, 1.1, 0.9], [1.0, 1.1, 0.9])}.items():
            for k in range(3):
                records += [run("off", seq, off[k], 0.05 * k), run("events", seq, ev[k], 0.05 * k)]
        table = ratio_to_off_table(records)
        cell = table.cells[("events", ("a", "high"))]
        lo, hi = repeats.ratio_interval([([0.5, 0.6, 0.4], [1.0, 1.2, 0.8])])
        self.assertEqual(cell, f"0.50 [{lo:.2f}-{hi:.2f}]")
        gm = table.cells[("events", ("geomean", "high"))]
        self.assertTrue(gm.startswith(f"{0.5 ** 0.5:.2f} ["), gm)
