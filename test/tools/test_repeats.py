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
