"""The Python module `impactfit` against the CLI (docs/python.md).

Run by CTest (PythonModule) under /usr/bin/python3 with IMPACTFIT_PYTHON_DIR
(the folder of impactfit*.so), IMPACTFIT_BIN (the CLI) and IMPACTFIT_SOURCE_DIR.
The module must give the numbers `impactfit predict --json` and `impactfit fit`
give, and the CLI's error messages as ValueError.
"""
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import unittest
import warnings

import numpy as np

sys.path.insert(0, os.environ["IMPACTFIT_PYTHON_DIR"])
import impactfit  # noqa: E402

BIN = os.environ["IMPACTFIT_BIN"]
SOURCE = pathlib.Path(os.environ["IMPACTFIT_SOURCE_DIR"])
RECORDS = SOURCE / "data" / "records" / "paper80"
FEATURES = SOURCE / "docs" / "recalibration-paper" / "features.csv"
SUMMARY_KEYS = ["Fr0", "t_bar_s", "T_s", "t_p_s", "f_p_kN_per_m", "t_p_first_s", "f_res_kN_per_m",
                "h_res_m", "h_res_star", "k_res_star", "u_r_m_per_s", "c_n", "b", "c1", "c2",
                "impulse_kNs_per_m", "t_end_s", "dt_s", "rho_kg_per_m3", "u_m_m_per_s"]


def cli(*args, check=True):
    p = subprocess.run([BIN, *args], capture_output=True, text=True, check=False)
    if check and p.returncode != 0:
        raise AssertionError(f"impactfit {' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    return p


def cli_json(*args):
    return json.loads(cli(*args, "--json").stdout)


class TmpDir(unittest.TestCase):
    def setUp(self):
        self._tmp = tempfile.TemporaryDirectory()
        self.tmp = pathlib.Path(self._tmp.name)

    def tearDown(self):
        self._tmp.cleanup()


class PredictTest(TmpDir):
    def assert_same_summary(self, mine, theirs, keys=SUMMARY_KEYS):
        for k in keys:
            self.assertIn(k, theirs, k)
            self.assertEqual(mine[k], theirs[k], k)  # the same code path: the same bits

    def test_case_matches_cli(self):
        for case in ("T01", "T07", "C80"):
            with self.subTest(case=case):
                mine = impactfit.predict(case=case)
                theirs = cli_json("predict", "--case", case)
                self.assert_same_summary(mine, theirs)
                self.assertEqual(mine["case"], theirs["case"])
                self.assertEqual(mine["contact_height_shape"], theirs["contact_height_shape"])
                self.assertEqual(mine["validity"], theirs["validity"])

    def test_explicit_inputs_and_options_match_cli(self):
        args = dict(h0=2.5, alpha0=90.0, u0=6.0, n0=0.5, L=40.0, D=0.1, rho_s=2500.0, um=150.0,
                    t_end=2.0, dt=5e-4, contact_height="hyperbolic")
        mine = impactfit.predict(**{k: v for k, v in args.items()})
        theirs = cli_json("predict", "--h0", "2.5", "--alpha0", "90", "--u0", "6", "--n0", "0.5",
                          "--L", "40", "--D", "0.1", "--rho-s", "2500", "--um", "150",
                          "--t-end", "2", "--dt", "5e-4", "--contact-height", "hyperbolic")
        self.assert_same_summary(mine, theirs)
        self.assertEqual(mine["validity"], theirs["validity"])

    def test_curve_matches_cli_csv(self):
        out = self.tmp / "t01.csv"
        cli("predict", "--case", "T01", "--t-end", "3", "-o", str(out))
        table = np.genfromtxt(out, delimiter=",", names=True, comments="#")
        mine = impactfit.predict(case="T01", t_end=3.0)
        self.assertIsInstance(mine["t_s"], np.ndarray)
        self.assertEqual(mine["t_s"].shape, table["t_s"].shape)
        np.testing.assert_allclose(mine["t_s"], table["t_s"], rtol=0, atol=1e-12)
        # The CSV prints a limited number of digits.
        np.testing.assert_allclose(mine["force_kN_per_m"], table["force_kN_per_m"], rtol=1e-6,
                                   atol=1e-9)
        np.testing.assert_allclose(mine["contact_height_m"], table["contact_height_m"], rtol=1e-6,
                                   atol=1e-9)
        i = int(np.argmax(mine["force_kN_per_m"]))
        self.assertEqual(mine["force_kN_per_m"][i], mine["f_p_kN_per_m"])
        self.assertAlmostEqual(mine["t_s"][i], mine["t_p_s"], places=12)

    def test_band_from_a_refit_matches_cli(self):
        coeffs = self.tmp / "refit.json"
        cli("fit", str(FEATURES), "-o", str(coeffs))
        info = impactfit.coefficients(str(coeffs))
        self.assertTrue(info["prediction_band"])
        self.assertEqual(info["covariance"].shape, (18, 18))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a refit may say "not for design"
            mine = impactfit.predict(case="T01", coeffs=str(coeffs), band=95)
        theirs = cli_json("predict", "--case", "T01", "--coeffs", str(coeffs), "--band", "95")
        band_keys = ["f_p_kN_per_m_lo", "f_p_kN_per_m_hi", "impulse_kNs_per_m_lo",
                     "impulse_kNs_per_m_hi", "f_res_kN_per_m_lo", "f_res_kN_per_m_hi",
                     "band_level_percent"]
        self.assert_same_summary(mine, theirs, SUMMARY_KEYS + band_keys)
        self.assertEqual(mine["band_note"], theirs["band_note"])
        self.assertTrue(np.all(mine["f_lo_kN_per_m"] <= mine["force_kN_per_m"]))
        self.assertTrue(np.all(mine["f_hi_kN_per_m"] >= mine["force_kN_per_m"]))
        self.assertLess(mine["f_p_kN_per_m_lo"], mine["f_p_kN_per_m"])
        self.assertGreater(mine["f_p_kN_per_m_hi"], mine["f_p_kN_per_m"])

    def test_published_set_has_no_band(self):
        self.assertFalse(impactfit.coefficients()["prediction_band"])
        self.assertIsNone(impactfit.coefficients()["covariance"])
        with self.assertRaises(ValueError):
            impactfit.predict(case="T01", band=95)


class ErrorTest(unittest.TestCase):
    def assert_same_error(self, kwargs, cli_args):
        with self.assertRaises(ValueError) as ctx:
            impactfit.predict(**kwargs)
        p = cli("predict", *cli_args, check=False)
        self.assertEqual(p.returncode, 2)
        cli_lines = [l[len("error: "):] for l in p.stderr.splitlines() if l.startswith("error: ")]
        self.assertEqual(str(ctx.exception).splitlines(), cli_lines)

    def test_bad_inputs_are_value_errors_with_the_cli_message(self):
        self.assert_same_error(dict(h0=-1.0, alpha0=60.0, u0=8.0, n0=0.45),
                               ["--h0", "-1", "--alpha0", "60", "--u0", "8", "--n0", "0.45"])
        self.assert_same_error(dict(h0=3.0, alpha0=120.0, u0=8.0, n0=1.5),
                               ["--h0", "3", "--alpha0", "120", "--u0", "8", "--n0", "1.5"])
        self.assert_same_error(dict(case="T01", dt=0.5), ["--case", "T01", "--dt", "0.5"])
        self.assert_same_error(dict(case="T01", band=150.0), ["--case", "T01", "--band", "150"])
        self.assert_same_error(dict(case="X99"), ["--case", "X99"])
        self.assert_same_error(dict(h0=3.0, alpha0=90.0, u0=8.0, n0=0.45, contact_height="tbar"),
                               ["--h0", "3", "--alpha0", "90", "--u0", "8", "--n0", "0.45",
                                "--contact-height", "tbar"])

    def test_missing_inputs(self):
        with self.assertRaisesRegex(ValueError, "--u0: required"):
            impactfit.predict(h0=3.0, alpha0=60.0, n0=0.45)
        with self.assertRaisesRegex(ValueError, "not both"):
            impactfit.predict(3.0, case="T01")

    def test_missing_coefficient_file(self):
        with self.assertRaises(ValueError) as ctx:
            impactfit.predict(case="T01", coeffs="/nonexistent/coeffs.json")
        self.assertIn("/nonexistent/coeffs.json", str(ctx.exception))

    def test_bad_dataset(self):
        with tempfile.NamedTemporaryFile(suffix=".h5") as f:
            f.write(b"not hdf5")
            f.flush()
            with self.assertRaises(ValueError) as ctx:
                impactfit.read_dataset(f.name)
            self.assertIn(f.name, str(ctx.exception))


class ValidityTest(unittest.TestCase):
    def test_check_matches_cli(self):
        for args, cli_args in [
                (dict(case="T01"), ["--case", "T01"]),
                (dict(h0=3.0, alpha0=30.0, u0=20.0, n0=0.45, L=30.0, D=0.5),
                 ["--h0", "3", "--alpha0", "30", "--u0", "20", "--n0", "0.45", "--L", "30",
                  "--D", "0.5"])]:
            with self.subTest(args=args):
                mine = impactfit.check(**args)
                p = cli("check", *cli_args, "--json", check=False)
                self.assertIn(p.returncode, (0, 3))
                theirs = json.loads(p.stdout)
                self.assertEqual(mine, theirs)
                self.assertEqual(mine["any_fail"], p.returncode == 3)
        outside = impactfit.check(h0=3.0, alpha0=30.0, u0=20.0, n0=0.45)
        failed = {c["name"] for c in outside["conditions"] if c["status"] == "fail"}
        self.assertIn("Fr0", failed)
        self.assertIn("alpha0", failed)


class LawsTest(unittest.TestCase):
    def test_terms_match_predict(self):
        terms = impactfit.terms(case="T01")
        summary = impactfit.predict(case="T01")
        self.assertEqual(terms["status"], "ok")
        for k in ("Fr0", "h_res_star", "k_res_star", "c_n", "b", "c1", "c2", "u_r_m_per_s"):
            self.assertEqual(terms[k], summary[k], k)

    def test_vectorized_laws_are_the_terms(self):
        c = impactfit.coefficients()
        v, mat = c["values"], c["material"]
        cases = [impactfit.terms(h0=3.0, alpha0=a, u0=u, n0=0.45) for a, u in
                 [(40.0, 2.0), (60.0, 8.0), (90.0, 12.0)]]
        fr0 = np.array([t["Fr0"] for t in cases])
        alpha0 = np.array([40.0, 60.0, 90.0])
        np.testing.assert_array_equal(
            impactfit.h_res_star(fr0, alpha0, v["a1_slope"], v["a1_intercept"]),
            [t["h_res_star"] for t in cases])
        np.testing.assert_array_equal(
            impactfit.k_res_star(fr0, mat["k_p"], v["kres_break"], v["kres_exponent"]),
            [t["k_res_star"] for t in cases])
        np.testing.assert_array_equal(
            impactfit.c_n(np.full(3, cases[0]["psi0"]), v["cn_slope"], v["cn_intercept"]),
            [t["c_n"] for t in cases])
        np.testing.assert_array_equal(
            impactfit.growth_rate_b(fr0, alpha0, v["b_decay"], v["a2_quad"], v["a2_lin"],
                                    v["a2_const"]), [t["b"] for t in cases])
        np.testing.assert_array_equal(
            impactfit.rarefaction_velocity(fr0, mat["u_m_m_per_s"], v["ur_coeff"],
                                           v["ur_exponent"]), [t["u_r_m_per_s"] for t in cases])
        np.testing.assert_array_equal(
            impactfit.decay_shape_c1(fr0, alpha0, v["c1_amp"], v["a3_slope"], v["a3_intercept"]),
            [t["c1"] for t in cases])
        np.testing.assert_array_equal(
            impactfit.decay_speed_c2(fr0, alpha0, v["c2_slope"], v["a4_slope"],
                                     v["a4_intercept"]), [t["c2"] for t in cases])

    def test_k_res_star_is_continuous_at_its_breakpoints(self):
        k = impactfit.k_res_star(np.array([0.41, 1.0, 1.0 + 1e-12]), 3.85, 0.41, -2.5)
        np.testing.assert_allclose(k, 3.85, rtol=1e-9)

    def test_undefined_terms(self):
        t = impactfit.terms(h0=3.0, alpha0=90.0, u0=8.0, n0=0.45, contact_height="tbar")
        self.assertEqual(t["status"], "t_bar = 0")
        self.assertIsNone(t["c1"])
        self.assertGreater(t["Fr0"], 0)
        # Fr0^2 + a1 <= 0 (a1_intercept lowered): h_res* undefined, the terms before it given.
        doc = json.loads(pathlib.Path(impactfit.published_coefficients_path()).read_text())
        for c in doc["coefficients"]:
            if c["name"] == "a1_intercept":
                c["value"] = -5.0
        with tempfile.TemporaryDirectory() as tmp:
            path = pathlib.Path(tmp) / "low_a1.json"
            path.write_text(json.dumps(doc))
            t = impactfit.terms(h0=3.0, alpha0=60.0, u0=2.0, n0=0.45, coeffs=str(path))
            with self.assertRaises(ValueError):
                impactfit.predict(h0=3.0, alpha0=60.0, u0=2.0, n0=0.45, coeffs=str(path))
        self.assertEqual(t["status"], "h_res undefined")
        self.assertIsNone(t["h_res_star"])
        self.assertLess(t["h_res_star_sq"], 0)
        self.assertIsNotNone(t["c_n"])
        self.assertEqual(len(impactfit.coefficient_names()), 18)
        self.assertEqual(impactfit.law_names(), ["a1", "kres", "cn", "b", "ur", "c1", "c2"])


class DatasetTest(unittest.TestCase):
    def test_bundled_record_as_arrays(self):
        path = RECORDS / "C23.h5"
        ds = impactfit.read_dataset(str(path))
        self.assertEqual(ds["id"], "C23")
        self.assertEqual(ds["source"], "dem")
        t, f = ds["t_s"], ds["channels"]["force_kN_per_m"]
        self.assertIsInstance(f, np.ndarray)
        self.assertEqual(f.shape, t.shape)
        self.assertGreater(t.size, 100)
        self.assertTrue(np.all(np.diff(t) > 0))
        self.assertEqual(ds["units"]["force_kN_per_m"], "kN/m")
        self.assertEqual(ds["inputs"]["alpha0_deg"], 60.0)
        self.assertEqual(ds["inputs"]["h0_m"], 3.0)
        # The record's peak is of the order of the published prediction for T01.
        predicted = impactfit.predict(case="T01")["f_p_kN_per_m"]
        self.assertGreater(float(f.max()), 0.3 * predicted)
        self.assertLess(float(f.max()), 3.0 * predicted)

    def test_same_arrays_as_h5py(self):
        try:
            import h5py
        except ImportError:
            self.skipTest("h5py not installed")
        path = RECORDS / "C01.h5"
        ds = impactfit.read_dataset(str(path))
        with h5py.File(path, "r") as h:
            ts = h["time_series"]
            np.testing.assert_array_equal(ds["t_s"], ts["t_s"][()])
            self.assertEqual(list(ds["channels"]), [n for n in ts if n != "t_s"])
            np.testing.assert_array_equal(ds["channels"]["force_kN_per_m"],
                                          ts["force_kN_per_m"][()])


class FitTest(TmpDir):
    def test_fit_from_feature_table_matches_cli(self):
        out = self.tmp / "refit.json"
        p = cli("fit", str(FEATURES), "-o", str(out), check=False)
        self.assertIn(p.returncode, (0, 1), p.stderr)
        theirs = {c["name"]: c for c in json.loads(out.read_text())["coefficients"]}
        mine = impactfit.fit_laws(str(FEATURES))
        self.assertEqual(len(mine["coefficients"]), 18)
        self.assertIn(mine["table"], p.stdout)
        fitted = 0
        for c in mine["coefficients"]:
            t = theirs[c["name"]]
            self.assertEqual(c["value"], t.get("value"), c["name"])
            self.assertEqual(c["std_error"], t.get("std_error"), c["name"])
            fitted += c["status"] == "fitted"
        self.assertGreater(fitted, 0)

    def test_bad_fit_options(self):
        with self.assertRaisesRegex(ValueError, "--laws = zz; must be among"):
            impactfit.fit_laws(str(FEATURES), laws=["zz"])
        with self.assertRaisesRegex(ValueError, "--loss-scale"):
            impactfit.fit_laws(str(FEATURES), loss_scale=-1.0)


if __name__ == "__main__":
    unittest.main()
