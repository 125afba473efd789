#!/usr/bin/python3
"""End-to-end tests of scripts/plot.py, report.py, plot_sweep.py, collect_runs.py
and plot_tune.py on short runs of the real binary.

    /usr/bin/python3 tests/plots/test_plots.py QUADSIM SOURCE_DIR [unittest options, e.g. -k Report]

Every image is checked to exist, decode, have its fixed pixel size and not be
blank; the report is checked to contain every table, heading and figure, each
referenced image existing.
"""

import html.parser
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import h5py
import matplotlib.image
import numpy as np

QUADSIM: Path
SOURCE: Path
PYTHON = sys.executable  # the interpreter running this test, with numpy/h5py/matplotlib

FIGURE_KEYS = ("tracking", "path3d", "errors", "disturbance", "control", "sliding")
# (width, height) in pixels: plot.py's figure sizes at 100 dpi.
FIGURE_PIXELS = {key: (1300, 750) for key in FIGURE_KEYS} | {"path3d": (800, 700)}
SWEEP_PIXELS = (800, 600)
CASES = ("case1", "case2", "case3", "case4")
SHORT = "simulation.duration=1.0"


def run(*command, expect=0, cwd=None) -> subprocess.CompletedProcess:
    completed = subprocess.run([str(part) for part in command], capture_output=True, text=True,
                               cwd=cwd, timeout=300)
    if completed.returncode != expect:
        raise AssertionError(f"{' '.join(map(str, command))} exited {completed.returncode}, "
                             f"expected {expect}\nstdout:\n{completed.stdout}\nstderr:\n{completed.stderr}")
    return completed


def script(name: str) -> list:
    return [PYTHON, SOURCE / "scripts" / name]


def simulate(scenario: Path, output: Path, *options, expect=0) -> Path:
    run(QUADSIM, scenario, "-o", output, "--quiet", *options, expect=expect)
    return output


class ImageChecks(unittest.TestCase):
    def assert_image(self, path: Path, size: tuple[int, int]) -> None:
        """Exists, decodes as PNG, has `size` (width, height), and shows something:
        many distinct colours and a spread of brightness, which a blank or
        single-colour canvas lacks."""
        self.assertTrue(path.is_file(), f"{path} missing")
        with path.open("rb") as file:
            self.assertEqual(file.read(8), b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG")
        pixels = matplotlib.image.imread(path)
        self.assertEqual((pixels.shape[1], pixels.shape[0]), size, f"{path} pixel size")
        rgb = pixels[..., :3].reshape(-1, 3)
        packed = np.round(rgb * 255).astype(np.uint32) @ np.array([1 << 16, 1 << 8, 1], np.uint32)
        colours = np.unique(packed).size
        self.assertGreater(colours, 50, f"{path} has only {colours} colours")
        self.assertGreater(float(rgb.mean(axis=1).std()), 0.05, f"{path} looks blank")


class PlotCompletedTest(ImageChecks):
    """plot.py on a short completed run of case 3."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        cls.result = simulate(SOURCE / "configs" / "case3.yaml", cls.dir / "case3.h5", "--set", SHORT)

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_writes_every_figure_as_png_beside_the_result(self):
        completed = run(*script("plot.py"), self.result)
        listed = completed.stdout.split()
        for key in FIGURE_KEYS:
            path = self.dir / "case3_figures" / f"{key}.png"
            self.assertIn(str(path), listed)
            self.assert_image(path, FIGURE_PIXELS[key])

    def test_svg_format(self):
        run(*script("plot.py"), self.result, "-o", self.dir / "svg", "--format", "svg")
        for key in FIGURE_KEYS:
            text = (self.dir / "svg" / f"{key}.svg").read_text()
            self.assertIn("<svg", text)

    def test_titles_name_the_scenario_and_fit(self):
        sys.path.insert(0, str(SOURCE / "scripts"))
        import plot
        result = plot.load_result(self.result)
        figure = plot.plot_disturbance(result)
        texts = [text.get_text() for text in figure.texts]
        self.assertTrue(any(text.startswith("case3:") for text in texts), texts)
        fit_phi = result.metric("disturbance", "phi", "FIT")
        titles = [ax.get_title() for ax in figure.axes]
        self.assertIn(f"FIT {fit_phi:.2f} %", titles[0])
        self.assertFalse(any("DIVERGED" in text for text in texts))


class PlotDivergedTest(ImageChecks):
    """plot.py on a result that diverged: plotted up to the failure, titles say so."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        cls.result = simulate(SOURCE / "tests" / "plots" / "unstable.yaml", cls.dir / "unstable.h5",
                              expect=3)

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_plots_up_to_the_failure(self):
        completed = run(*script("plot.py"), self.result, "-o", self.dir / "figures")
        self.assertIn("diverged", completed.stderr)
        for key in FIGURE_KEYS:
            self.assert_image(self.dir / "figures" / f"{key}.png", FIGURE_PIXELS[key])

    def test_title_says_diverged_and_when(self):
        sys.path.insert(0, str(SOURCE / "scripts"))
        import plot
        result = plot.load_result(self.result)
        self.assertTrue(result.diverged)
        self.assertLess(result.time[-1], result.duration)
        for _, _, make in plot.FIGURES:
            figure = make(result)
            texts = " ".join(text.get_text() for text in figure.texts)
            self.assertIn("DIVERGED", texts)
            self.assertIn(f"t = {result.failure_time:g} s", texts)


def add_beyond_datasets(path: Path, lumped_equals_d: bool = False) -> None:
    """Adds to a real result what SPEC §12.3, §13.2 and §13.7 record, with plausible
    values: a noisy /trajectory/measurement, rotor speeds clamped to the limits the
    scenario_yaml gains ([100, 600] rad/s), applied inputs lagging the commanded
    ones, a lumped disturbance (d itself if `lumped_equals_d`), FIT_lumped and
    /metrics/actuators."""
    rng = np.random.default_rng(7)
    with h5py.File(path, "r+") as file:
        trajectory = file["trajectory"]
        time, state = trajectory["time"][:], trajectory["state"][:]
        control, disturbance = trajectory["control"][:], trajectory["disturbance"][:]

        def put(name, values, columns, units):
            if name in trajectory:  # lumped_disturbance is in every result (SPEC §13.7)
                del trajectory[name]
            dataset = trajectory.create_dataset(name, data=values)
            dataset.attrs["columns"], dataset.attrs["units"] = columns, units

        sigma = np.array([0.002, 0.002, 0.002, 0.01, 0.01, 0.01])
        put("measurement", state[:, 0::2] + sigma * rng.standard_normal((time.size, 6)),
            "phi,theta,psi,x,y,z", "rad,rad,rad,m,m,m")
        hover = np.sqrt(control[:, :1] / 4 / 1e-5)  # f = k_f w^2, k_f = 1e-5
        speed = np.clip(hover + 40 * np.sin(np.outer(time, [3, 4, 5, 6])), 100, 600)
        put("rotor_speed", speed, "w1,w2,w3,w4", "rad/s,rad/s,rad/s,rad/s")
        applied = control[:, :4].copy()
        for k in range(1, time.size):
            applied[k] = applied[k - 1] + 0.3 * (control[k, :4] - applied[k - 1])
        put("applied_control", applied, "U1,U2,U3,U4", "N,N m,N m,N m")
        lumped = disturbance if lumped_equals_d else (
            disturbance + 0.3 * np.sin(np.outer(time, np.arange(1, 7))))
        put("lumped_disturbance", lumped, "phi,theta,psi,x,y,z",
            trajectory["disturbance"].attrs["units"])
        # The stored scenario names rotors and their limits, as a rotor run's would.
        scenario_yaml = file.attrs["scenario_yaml"]
        if isinstance(scenario_yaml, bytes):
            scenario_yaml = scenario_yaml.decode()
        scenario_yaml = re.sub(r"actuators:\n(  .*\n)*", "", scenario_yaml)
        file.attrs["scenario_yaml"] = (scenario_yaml + "actuators:\n  model: rotors\n"
                                       "  min_speed: 100\n  max_speed: 600\n")
        table = file["metrics/disturbance"][:]
        table["FIT_lumped"], table["RMSE_lumped"] = table["FIT"] + 1.5, 0.8 * table["RMSE"]
        del file["metrics/disturbance"]
        file["metrics/disturbance"] = table
        actuators = np.zeros(4, [("rotor", "S8"), ("saturated_time", "<f8"), ("max_speed", "<f8"),
                                 ("mean_speed", "<f8")])
        actuators["rotor"] = [b"w1", b"w2", b"w3", b"w4"]
        actuators["saturated_time"] = [0.1, 0.2, 0.0, 0.05]
        file["metrics/actuators"] = actuators


class PlotBeyondTest(ImageChecks):
    """plot.py on a result with rotor speeds, applied inputs, a measurement and a
    lumped disturbance (fabricated on a short case 3 run: no scenario makes them yet)."""

    OPTIONAL_KEYS = ("rotors", "applied", "measurement")

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        cls.plain = simulate(SOURCE / "configs" / "case3.yaml", cls.dir / "plain.h5", "--set", SHORT)
        cls.result = cls.dir / "beyond.h5"
        cls.result.write_bytes(cls.plain.read_bytes())
        add_beyond_datasets(cls.result)
        sys.path.insert(0, str(SOURCE / "scripts"))
        import plot
        cls.plot = plot

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_writes_the_optional_figures_too(self):
        completed = run(*script("plot.py"), self.result, "-o", self.dir / "figures")
        listed = completed.stdout.split()
        for key in (*FIGURE_KEYS, *self.OPTIONAL_KEYS):
            path = self.dir / "figures" / f"{key}.png"
            self.assertIn(str(path), listed)
            self.assert_image(path, FIGURE_PIXELS.get(key, (1300, 750)))
        self.assertEqual(len(listed), len(FIGURE_KEYS) + len(self.OPTIONAL_KEYS))

    def test_a_result_without_them_has_none(self):
        keys = [key for key, _, _ in self.plot.figures_of(self.plot.load_result(self.plain))]
        self.assertEqual(keys, list(FIGURE_KEYS))

    def test_rotor_limits_come_from_the_scenario(self):
        result = self.plot.load_result(self.result)
        self.assertEqual(self.plot.speed_limits(result), (100.0, 600.0))
        figure = self.plot.plot_rotors(result)
        # max_speed 600 is reached and drawn; min_speed 100 is far below and named
        for ax in figure.axes:
            levels = [line.get_ydata()[0] for line in ax.get_lines() if line.get_linestyle() == "-."]
            self.assertEqual(levels, [600.0])
            self.assertIn("(min 100 far below)", ax.get_title())
        self.assertIn("saturated 0.2 s", figure.axes[1].get_title())
        self.assertIn("[100, 600] rad/s", " ".join(text.get_text() for text in figure.texts))

    def test_rotor_limits_default_to_spec(self):
        result = self.plot.load_result(self.plain)
        self.assertEqual(self.plot.speed_limits(result), (0.0, 1000.0))

    def test_applied_against_commanded(self):
        result = self.plot.load_result(self.result)
        figure = self.plot.plot_applied(result)
        applied, _ = result.series["applied_control"].column("U2")
        commanded, _ = result.series["control"].column("U2")
        lines = {line.get_label(): line.get_ydata() for line in figure.axes[1].get_lines()}
        np.testing.assert_array_equal(lines["applied"], applied)
        np.testing.assert_array_equal(lines["commanded"], commanded)

    def test_measurement_against_truth_with_its_error_statistics(self):
        result = self.plot.load_result(self.result)
        figure = self.plot.plot_measurement(result)
        # x is the fourth panel; the fabricated noise has sd 0.01 m
        match = re.search(r"y − q: mean (\S+),  sd (\S+)$", figure.axes[3].get_title())
        self.assertIsNotNone(match, figure.axes[3].get_title())
        self.assertLess(abs(float(match.group(1))), 0.002)
        self.assertAlmostEqual(float(match.group(2)), 0.01, delta=0.001)
        labels = [line.get_label() for line in figure.axes[3].get_lines()]
        self.assertEqual(sorted(labels), ["measured y", "true q"])

    def test_disturbance_figure_adds_the_lumped_disturbance(self):
        result = self.plot.load_result(self.result)
        self.assertTrue(self.plot.lumped_differs(result))
        figure = self.plot.plot_disturbance(result)
        legend = [text.get_text() for legend in figure.legends for text in legend.get_texts()]
        self.assertIn("lumped δ", legend)
        fit_lumped = result.metric("disturbance", "z", "FIT_lumped")
        self.assertIn(f"FIT_δ {fit_lumped:.2f} %", figure.axes[5].get_title())

    def test_lumped_equal_to_d_is_not_drawn(self):
        path = self.dir / "lumped_is_d.h5"
        path.write_bytes(self.plain.read_bytes())
        add_beyond_datasets(path, lumped_equals_d=True)
        result = self.plot.load_result(path)
        self.assertFalse(self.plot.lumped_differs(result))
        figure = self.plot.plot_disturbance(result)
        legend = [text.get_text() for legend in figure.legends for text in legend.get_texts()]
        self.assertEqual(legend, ["disturbance d", "estimate d̂"])
        self.assertNotIn("FIT_δ", figure.axes[0].get_title())

    def test_a_dataset_that_does_not_match_its_columns_is_rejected(self):
        path = self.dir / "bad_columns.h5"
        path.write_bytes(self.plain.read_bytes())
        with h5py.File(path, "r+") as file:
            dataset = file.create_dataset("trajectory/rotor_speed", data=np.zeros((3, 4)))
            dataset.attrs["columns"], dataset.attrs["units"] = "w1,w2,w3,w4", "rad/s,rad/s,rad/s,rad/s"
        completed = run(*script("plot.py"), path, "-o", self.dir / "bad", expect=2)
        self.assertIn("/trajectory/rotor_speed does not match", completed.stderr)


class PlotRejectsTest(unittest.TestCase):
    """plot.py exits 2 with a message naming the problem."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def assert_rejected(self, path: Path, message: str) -> None:
        completed = run(*script("plot.py"), path, "-o", self.dir / "out", expect=2)
        self.assertIn(message, completed.stderr)
        self.assertFalse((self.dir / "out").exists())

    def test_result_without_trajectory(self):
        result = simulate(SOURCE / "configs" / "case3.yaml", self.dir / "metrics_only.h5",
                          "--set", SHORT, "--no-trajectory")
        self.assert_rejected(result, "no /trajectory")

    def test_not_hdf5(self):
        self.assert_rejected(SOURCE / "configs" / "case3.yaml", "not a quadsim result")

    def test_hdf5_of_something_else(self):
        path = self.dir / "other.h5"
        with h5py.File(path, "w") as file:
            file["trajectory/time"] = np.arange(3.0)
        self.assert_rejected(path, "not a quadsim result")

    def test_missing_file(self):
        self.assert_rejected(self.dir / "absent.h5", "absent.h5")


class HeadingsTablesImages(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.headings, self.tables, self.images = [], [], []
        self._heading = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag in ("h1", "h2", "h3"):
            self._heading = ""
        elif tag == "table":
            self.tables.append(attrs.get("id"))
        elif tag == "img":
            self.images.append(attrs["src"])

    def handle_data(self, data):
        if self._heading is not None:
            self._heading += data

    def handle_endtag(self, tag):
        if tag in ("h1", "h2", "h3") and self._heading is not None:
            self.headings.append(self._heading.strip())
            self._heading = None


class ReportTest(ImageChecks):
    """report.py --run on the four cases shortened to 1 s."""

    EXPECTED_TABLES = (["runs", "findings-compensation", "findings-fit", "findings-chattering",
                        "findings-attitude"]
                       + [f"paper-{case}" for case in CASES]
                       + [f"{case}-{table}" for case in CASES
                          for table in ("tracking", "disturbance", "control")])
    EXPECTED_HEADINGS = (["Runs", "Findings", "ISE reduction from compensation, case 1 → case 2",
                          "Disturbance reconstruction FIT per channel",
                          "Chattering: control total variation, sign (case 3) against tanh (case 4)",
                          "Attitude error peak-to-peak", "The paper's Tables 2–5 beside quadsim"]
                         + [f"Case {n}: Table {n + 1}" for n in range(1, 5)]
                         + [f"Case {n}: figures and metrics" for n in range(1, 5)])
    EXPECTED_IMAGES = [f"{case}/{key}.png" for case in CASES for key in FIGURE_KEYS]

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        cls.out = cls.dir / "report"
        run(*script("report.py"), "--run", "--quadsim", QUADSIM, "--configs", SOURCE / "configs",
            "--results", cls.dir / "results", "-o", cls.out, "--set", SHORT)
        cls.html = (cls.out / "index.html").read_text(encoding="utf-8")
        cls.markdown = (cls.out / "report.md").read_text(encoding="utf-8")

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_html_has_every_table_heading_and_figure(self):
        parsed = HeadingsTablesImages()
        parsed.feed(self.html)
        self.assertEqual(sorted(parsed.tables), sorted(self.EXPECTED_TABLES))
        for heading in self.EXPECTED_HEADINGS:
            self.assertIn(heading, parsed.headings)
        self.assertEqual(sorted(parsed.images), sorted(self.EXPECTED_IMAGES))
        for src in parsed.images:
            self.assertFalse(Path(src).is_absolute() or src.startswith(("http:", "https:")),
                             f"{src}: the page must work from its folder")
            _, key = src.removesuffix(".png").split("/")
            self.assert_image(self.out / src, FIGURE_PIXELS[key])

    def test_markdown_twin_has_the_same_content(self):
        headings = [line.lstrip("#").strip() for line in self.markdown.splitlines()
                    if line.startswith("#")]
        for heading in self.EXPECTED_HEADINGS:
            self.assertIn(heading, headings)
        tables = re.findall(r"<!-- table: ([\w-]+) -->", self.markdown)
        self.assertEqual(sorted(tables), sorted(self.EXPECTED_TABLES))
        images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", self.markdown)
        self.assertEqual(sorted(images), sorted(self.EXPECTED_IMAGES))
        for src in images:
            self.assertTrue((self.out / src).is_file(), src)

    def test_paper_values_sit_beside_quadsim(self):
        for printed in ("0.104884", "0.918579", "0.619259", "0.005050", "0.532516", "0.533590",
                        "96.56–96.57", "92–95"):
            self.assertIn(printed, self.html)
            self.assertIn(printed, self.markdown)
        with h5py.File(self.dir / "results" / "case1.h5") as file:
            ise_phi = float(file["metrics/tracking"][0]["ISE"])
        self.assertIn(f"| φ | 0.104884 | {ise_phi:.6f} |", self.markdown)

    def test_findings_match_the_results(self):
        variation = {}
        for case in ("case3", "case4"):
            with h5py.File(self.dir / "results" / f"{case}.h5") as file:
                variation[case] = float(file["metrics/control"][0]["total_variation"])
        ratio = variation["case3"] / variation["case4"]
        self.assertRegex(self.markdown, rf"\| U1 \| [^|]+ \| [^|]+ \| {ratio:.3g}× \|")

    def test_short_runs_are_flagged(self):
        self.assertIn("other than the paper's 15 s", self.markdown)

    def test_missing_results_are_an_error(self):
        completed = run(*script("report.py"), "--results", self.dir / "none", "-o",
                        self.dir / "unused", expect=2)
        self.assertIn("--run", completed.stderr)


class ReportExtrasTest(ImageChecks):
    """report.py --convergence --beyond DIR, on 1 s runs: the convergence tables
    hold the runs' numbers, and each result in DIR gets its section and figures."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        cls.beyond = cls.dir / "beyond"
        cls.beyond.mkdir()
        simulate(SOURCE / "configs" / "case3.yaml", cls.beyond / "rotors.h5", "--set", SHORT)
        add_beyond_datasets(cls.beyond / "rotors.h5")
        simulate(SOURCE / "configs" / "case3.yaml", cls.beyond / "metrics_only.h5", "--set", SHORT,
                 "--no-trajectory")
        cls.out = cls.dir / "report"
        run(*script("report.py"), "--run", "--quadsim", QUADSIM, "--configs", SOURCE / "configs",
            "--results", cls.dir / "results", "-o", cls.out, "--set", SHORT, "--convergence",
            "--beyond", cls.beyond)
        cls.html = (cls.out / "index.html").read_text(encoding="utf-8")
        cls.markdown = (cls.out / "report.md").read_text(encoding="utf-8")

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_convergence_tables_hold_the_runs_numbers(self):
        tables = re.findall(r"<!-- table: ([\w-]+) -->", self.markdown)
        for case in CASES:
            self.assertIn(f"convergence-{case}", tables)
        self.assertIn("## Step-size convergence", self.markdown)
        # case 3's phi ISE at dt/4, from a run made here
        completed = run(QUADSIM, SOURCE / "configs" / "case3.yaml", "--set", SHORT, "--set",
                        "simulation.dt=2.5e-5", "--no-trajectory", "--format", "csv",
                        "-o", self.dir / "quarter.h5")
        ise = next(float(line.split(",")[3]) for line in completed.stdout.splitlines()
                   if line.startswith("tracking,phi,ISE,"))
        section = self.markdown[self.markdown.index("<!-- table: convergence-case3 -->"):]
        self.assertRegex(section, rf"\| φ \| ISE \| [^|]+ \| [^|]+ \| {ise:.6g} \| [−+]")

    def test_beyond_sections_with_their_figures(self):
        parsed = HeadingsTablesImages()
        parsed.feed(self.html)
        self.assertIn("Beyond the paper", parsed.headings)
        self.assertIn("case3 (rotors.h5)", parsed.headings)
        beyond_images = sorted(src for src in parsed.images if src.startswith("beyond/"))
        expected = sorted(f"beyond/rotors/{key}.png" for key in
                          (*FIGURE_KEYS, *PlotBeyondTest.OPTIONAL_KEYS))
        self.assertEqual(beyond_images, expected)
        for src in beyond_images:
            self.assert_image(self.out / src, FIGURE_PIXELS.get(Path(src).stem, (1300, 750)))
        # /metrics/actuators and FIT_lumped appear as tables
        self.assertIn("beyond-rotors-actuators", parsed.tables)
        self.assertIn("FIT_lumped", self.markdown)

    def test_an_unplottable_result_is_named_and_skipped(self):
        self.assertIn("Warning: skipped metrics_only.h5", self.markdown)
        self.assertIn("no /trajectory", self.markdown)


class SweepTest(ImageChecks):
    """A shell-loop sweep collected into the aggregate table, and its heat map."""

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        run("sh", SOURCE / "tests" / "plots" / "sweep_loop.sh", QUADSIM, SOURCE, cls.dir)
        cls.table = cls.dir / "summary.csv"

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_table_has_the_sweep_columns(self):
        header = self.table.read_text().splitlines()[0].split(",")
        self.assertEqual(header[:5], ["run", "hash", "status", "controller.k1", "observer.alpha"])
        self.assertIn("tracking.phi.ISE", header)
        self.assertIn("disturbance.x.FIT", header)
        self.assertIn("control.U1.total_variation", header)
        self.assertEqual(len(self.table.read_text().splitlines()), 1 + 11)

    def test_heat_map(self):
        image = self.dir / "ise.png"
        run(*script("plot_sweep.py"), self.table, "--x", "controller.k1", "--y", "observer.alpha",
            "--metric", "tracking.phi.ISE", "--log-x", "--log-y", "--log-metric", "-o", image)
        self.assert_image(image, SWEEP_PIXELS)

    def test_missing_and_diverged_cells_are_blank(self):
        sys.path.insert(0, str(SOURCE / "scripts"))
        import plot_sweep
        columns, rows = plot_sweep.read_table(self.table)
        grid = plot_sweep.build_grid(columns, rows, "controller.k1", "observer.alpha",
                                     "tracking.phi.ISE", {})
        self.assertEqual(grid.x.labels, ["0.5", "1", "2", "4"])
        self.assertEqual(grid.y.labels, ["4", "8", "16"])
        missing = (grid.y.index("4"), grid.x.index("0.5"))
        diverged = (grid.y.index("16"), grid.x.index("4"))
        self.assertTrue(np.isnan(grid.values[missing]))
        self.assertEqual(grid.status[missing[0]][missing[1]], "")
        self.assertTrue(np.isnan(grid.values[diverged]))
        self.assertEqual(grid.status[diverged[0]][diverged[1]], "diverged")
        self.assertEqual(int(np.isfinite(grid.values).sum()), 10)

    def test_unknown_column_names_the_parameters(self):
        completed = run(*script("plot_sweep.py"), self.table, "--x", "controller.k2", "--y",
                        "observer.alpha", "--metric", "tracking.phi.ISE", expect=2)
        self.assertIn("controller.k1", completed.stderr)

    def test_a_third_varying_parameter_needs_where(self):
        # GIVEN a second run at (k1, alpha) = (1, 8) that differs in a third parameter
        table = self.dir / "three.csv"
        table.write_text(self.table.read_text())
        run(*script("collect_runs.py"), table, self.dir / "run.csv", "--set", "controller.k1=1",
            "--set", "observer.alpha=8", "--set", "controller.compensation=false")
        axes = ("--x", "controller.k1", "--metric", "tracking.phi.ISE")
        # THEN the heat map over k1 and alpha is ambiguous, and the message names the third
        completed = run(*script("plot_sweep.py"), table, *axes, "--y", "observer.alpha", expect=2)
        self.assertIn("controller.compensation", completed.stderr)
        # AND fixing alpha gives a map over k1 and the categorical third parameter
        image = self.dir / "where.png"
        run(*script("plot_sweep.py"), table, *axes, "--y", "controller.compensation",
            "--where", "observer.alpha=8.0", "-o", image)
        self.assert_image(image, SWEEP_PIXELS)


class SweepStatisticsTest(ImageChecks):
    """Means with their confidence bands from statistics.csv and paired.csv of a
    seeded sweep, and heat maps whose title and cell labels fit."""

    LONG_X = "disturbance.all.sines.0.amplitude"
    LONG_Y = "observer.filter_tau_of_the_super_twisting_observer_per_channel"
    LONG_METRIC = "control.U1.total_variation"

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        run(QUADSIM, "sweep", SOURCE / "tests" / "sweeps" / "monte_carlo.yaml", "-q",
            "--metrics-only", "-o", cls.dir / "mc")
        sys.path.insert(0, str(SOURCE / "scripts"))
        import plot_sweep
        cls.plot_sweep = plot_sweep
        # A 12 x 12 sweep table with long key names, diverged cells and values over
        # six decades, built directly (the heat map only reads the table).
        cls.grid_table = cls.dir / "grid.csv"
        lines = [f"run,hash,status,{cls.LONG_X},{cls.LONG_Y},{cls.LONG_METRIC}"]
        for i in range(12):
            for j in range(12):
                status = "diverged" if (i + j) % 7 == 0 else "completed"
                value = 10.0 ** (-6 + 0.5 * i) * (1 + 0.1 * j)
                lines.append(f"{12 * i + j},000000000000,{status},{0.25 * (i + 1)},{0.005 * (j + 1)},"
                             f"{value!r}")
        cls.grid_table.write_text("\n".join(lines) + "\n")

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def assert_texts_inside_figure(self, figure) -> None:
        figure.canvas.draw()
        renderer = figure.canvas.get_renderer()
        box = figure.bbox
        texts = list(figure.texts) + [t for ax in figure.axes for t in (ax.title, ax._left_title,
                                                                          ax._right_title)]
        self.assertTrue(any(t.get_text() for t in texts), "no title")
        for text in texts:
            if not text.get_text():
                continue
            extent = text.get_window_extent(renderer)
            self.assertGreaterEqual(extent.x0, box.x0, f"title cut off at the left: {text.get_text()!r}")
            self.assertLessEqual(extent.x1, box.x1, f"title cut off at the right: {text.get_text()!r}")
            self.assertLessEqual(extent.y1, box.y1, f"title cut off at the top: {text.get_text()!r}")

    def test_mean_and_band_over_one_key(self):
        image = self.dir / "mean.png"
        run(*script("plot_sweep.py"), self.dir / "mc" / "statistics.csv", "--x",
            "disturbance.all.offset", "--series", "controller.compensation", "--metric",
            "tracking.phi.ISE", "--log-x", "--log-metric", "-o", image)
        self.assert_image(image, SWEEP_PIXELS)

    def test_paired_differences_draw_against_zero(self):
        image = self.dir / "paired.png"
        run(*script("plot_sweep.py"), self.dir / "mc" / "paired.csv", "--x",
            "disturbance.all.offset", "--metric", "tracking.theta.RMSE", "-o", image)
        self.assert_image(image, SWEEP_PIXELS)
        columns, rows = self.plot_sweep.read_table(self.dir / "mc" / "paired.csv")
        plot = self.plot_sweep.build_bands(columns, rows, "disturbance.all.offset",
                                           "tracking.theta.RMSE", None, {})
        self.assertEqual(plot.series, "controller.compensation")  # the compared key
        self.assertEqual(plot.baseline, "true")
        self.assertEqual([band.label for band in plot.bands], ["false"])
        # Offset 50 diverges at every seed: no pair, no point.
        self.assertTrue(np.isfinite(plot.bands[0].mean[0]))
        self.assertTrue(np.isnan(plot.bands[0].mean[1]))

    def test_ticks_show_swept_numbers_to_four_digits(self):
        # A logspace value is written to the table with all 17 digits.
        table = self.dir / "logspace_statistics.csv"
        table.write_text("observer.filter_tau,metric,runs,n,excluded,mean,sd,min,max,ci_low,ci_high\n"
                         "0.005,tracking.phi.ISE,2,2,0,1.0,0.1,0.9,1.1,0.5,1.5\n"
                         "0.013572088082974531,tracking.phi.ISE,2,2,0,2.0,0.1,1.9,2.1,1.5,2.5\n")
        columns, rows = self.plot_sweep.read_table(table)
        plot = self.plot_sweep.build_bands(columns, rows, "observer.filter_tau",
                                           "tracking.phi.ISE", None, {}, log_x=True)
        figure = self.plot_sweep.plot_bands(plot, "tracking.phi.ISE", "t", False)
        try:
            labels = [label.get_text() for label in figure.axes[0].get_xticklabels()]
            self.assertEqual(labels, ["0.005", "0.01357"])
        finally:
            self.plot_sweep.plt.close(figure)

    def test_band_is_the_confidence_interval(self):
        table = self.dir / "constructed_statistics.csv"
        table.write_text("observer.filter_tau,sensors.noise,metric,runs,n,excluded,mean,sd,min,max,"
                         "ci_low,ci_high\n"
                         "0.01,0,tracking.phi.ISE,20,20,0,1.0,0.5,0.2,2.0,0.8,1.2\n"
                         "0.1,0,tracking.phi.ISE,20,19,1,2.0,0.5,0.2,3.0,1.5,2.5\n"
                         "1,0,tracking.phi.ISE,20,1,19,3.0,nan,3.0,3.0,nan,nan\n"
                         "0.01,0.1,tracking.phi.ISE,20,0,20,nan,nan,nan,nan,nan,nan\n"
                         "0.1,0.1,tracking.phi.ISE,20,20,0,4.0,1.0,2.0,6.0,3.5,4.5\n"
                         "1,0.1,tracking.phi.ISE,20,20,0,5.0,1.0,3.0,7.0,4.0,6.0\n")
        columns, rows = self.plot_sweep.read_table(table)
        plot = self.plot_sweep.build_bands(columns, rows, "observer.filter_tau",
                                           "tracking.phi.ISE", "sensors.noise", {})
        quiet, noisy = plot.bands
        np.testing.assert_array_equal(quiet.mean, [1.0, 2.0, 3.0])
        np.testing.assert_array_equal(quiet.low[:2], [0.8, 1.5])
        self.assertTrue(np.isnan(quiet.low[2]))  # n = 1: no interval
        self.assertTrue(np.isnan(noisy.mean[0]))  # n = 0: no point
        figure = self.plot_sweep.plot_bands(plot, "tracking.phi.ISE", "t", False)
        try:
            from matplotlib.collections import PolyCollection
            bands = [c for c in figure.axes[0].collections if isinstance(c, PolyCollection)]
            self.assertEqual(len(bands), 2)
            vertices = bands[0].get_paths()[0].vertices
            self.assertAlmostEqual(vertices[:, 1].min(), 0.8)
            self.assertAlmostEqual(vertices[:, 1].max(), 2.5)
        finally:
            self.plot_sweep.plt.close(figure)
        # Without --series the noise levels are two groups at each tau: named.
        with self.assertRaisesRegex(self.plot_sweep.SweepError, "fix sensors.noise"):
            self.plot_sweep.build_bands(columns, rows, "observer.filter_tau", "tracking.phi.ISE",
                                        None, {})
        image = self.dir / "band.png"
        run(*script("plot_sweep.py"), table, "--x", "observer.filter_tau", "--metric",
            "tracking.phi.ISE", "--where", "sensors.noise=0.1", "--log-x", "-o", image)
        self.assert_image(image, SWEEP_PIXELS)

    def test_long_titles_fit_inside_the_figure(self):
        columns, rows = self.plot_sweep.read_table(self.grid_table)
        grid = self.plot_sweep.build_grid(columns, rows, self.LONG_X, self.LONG_Y,
                                          self.LONG_METRIC, {})
        title = (f"{self.LONG_METRIC} over {self.LONG_X} × {self.LONG_Y}, "
                 f"controller.compensation = false\ngrid.csv: blank = no run or no value")
        figure = self.plot_sweep.plot_grid(grid, self.LONG_METRIC, title, True)
        try:
            self.assert_texts_inside_figure(figure)
        finally:
            self.plot_sweep.plt.close(figure)
        columns, rows = self.plot_sweep.read_table(self.dir / "mc" / "statistics.csv")
        plot = self.plot_sweep.build_bands(columns, rows, "disturbance.all.offset",
                                           self.LONG_METRIC, "controller.compensation", {})
        figure = self.plot_sweep.plot_bands(
            plot, self.LONG_METRIC,
            self.plot_sweep.statistics_title(plot, self.LONG_METRIC, {}, Path("statistics.csv")),
            False)
        try:
            self.assert_texts_inside_figure(figure)
        finally:
            self.plot_sweep.plt.close(figure)

    def test_cell_labels_fit_their_cells_at_12_by_12(self):
        columns, rows = self.plot_sweep.read_table(self.grid_table)
        grid = self.plot_sweep.build_grid(columns, rows, self.LONG_X, self.LONG_Y,
                                          self.LONG_METRIC, {})
        figure = self.plot_sweep.plot_grid(grid, self.LONG_METRIC, "12 x 12", True)
        try:
            ax = figure.axes[0]
            figure.canvas.draw()
            renderer = figure.canvas.get_renderer()
            x_edges, y_edges = grid.x.edges(), grid.y.edges()
            labels = {"number": 0, "status": 0}
            for text in ax.texts:
                x, y = text.get_position()
                i = int(np.searchsorted(x_edges, x)) - 1
                j = int(np.searchsorted(y_edges, y)) - 1
                corners = ax.transData.transform([(x_edges[i], y_edges[j]),
                                                  (x_edges[i + 1], y_edges[j + 1])])
                extent = text.get_window_extent(renderer)
                self.assertGreaterEqual(extent.x0, corners[:, 0].min(), text.get_text())
                self.assertLessEqual(extent.x1, corners[:, 0].max(), text.get_text())
                self.assertGreaterEqual(extent.y0, corners[:, 1].min(), text.get_text())
                self.assertLessEqual(extent.y1, corners[:, 1].max(), text.get_text())
                self.assertGreaterEqual(text.get_fontsize(), 6, "unreadably small")
                labels["status" if grid.status[j][i] == "diverged" else "number"] += 1
            diverged = sum(status == "diverged" for line in grid.status for status in line)
            self.assertEqual(labels["status"], diverged)  # every diverged cell is marked
            self.assertEqual(labels["number"], 144 - diverged)  # and every value is shown
            image = self.dir / "grid.png"
            figure.savefig(image, dpi=self.plot_sweep.DPI)
            self.assert_image(image, SWEEP_PIXELS)
        finally:
            self.plot_sweep.plt.close(figure)


class PlotTuneTest(ImageChecks):
    """plot_tune.py on two short tunes of case 3: a Pareto front (NSGA-II) and one
    objective (CMA-ES), 24 evaluations of 0.5 s each."""

    FRONT = ("tracking.x.ISE", "control.ux.total_variation")

    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.TemporaryDirectory()
        cls.dir = Path(cls.work.name)
        base = SOURCE / "configs" / "case3.yaml"
        cls.front = cls.tune("front", f"""base: {base}
set: {{controller.switching: tanh, simulation.duration: 0.5}}
parameters:
  controller.k1: {{bounds: [0.2, 5.0], scale: log}}
  controller.boundary_layer: {{bounds: [1.0e-4, 1.0], scale: log}}
objectives: [{cls.FRONT[0]}, {cls.FRONT[1]}]
algorithm: {{name: nsga2, population: 8, generations: 2, seed: 1}}
""")
        cls.single = cls.tune("single", f"""base: {base}
set: {{simulation.duration: 0.5}}
parameters:
  controller.k1: {{bounds: [0.1, 5.0], scale: log}}
objective: tracking.x.ISE
algorithm: {{name: cmaes, population: 8, generations: 2, seed: 1}}
""")
        sys.path.insert(0, str(SOURCE / "scripts"))
        import plot_tune
        cls.plot_tune = plot_tune

    @classmethod
    def tune(cls, name: str, text: str) -> Path:
        tune_file, folder = cls.dir / f"{name}.yaml", cls.dir / name
        tune_file.write_text(text)
        run(QUADSIM, "tune", tune_file, "-o", folder, "-q")
        return folder

    @classmethod
    def tearDownClass(cls):
        cls.work.cleanup()

    def test_front_and_best_per_generation(self):
        out = self.dir / "front_figures"
        listed = run(*script("plot_tune.py"), self.front, "-o", out).stdout.split()
        self.assertEqual(listed, [str(out / "best_per_generation.png"), str(out / "front.png")])
        self.assert_image(out / "best_per_generation.png", (1320, 480))  # two panels, 120 dpi
        self.assert_image(out / "front.png", (720, 540))

    def test_one_objective_has_no_front(self):
        listed = run(*script("plot_tune.py"), self.single).stdout.split()
        self.assertEqual(listed, [str(self.single / "best_per_generation.png")])
        self.assert_image(self.single / "best_per_generation.png", (660, 480))
        self.assertFalse((self.single / "front.png").exists())

    def test_best_per_generation_is_the_running_best_of_the_feasible(self):
        rows = self.plot_tune.read_rows(self.single / "evaluations.csv")
        generations, values = self.plot_tune.best_per_generation(rows, "tracking.x.ISE",
                                                                 "minimize")
        self.assertEqual(generations, [0, 1, 2])
        for generation, value in zip(generations, values):
            so_far = [float(row["tracking.x.ISE"]) for row in rows
                      if int(row["generation"]) <= generation and row["status"] == "feasible"]
            self.assertEqual(value, min(so_far))
        # the tuner's best.csv, the best evaluation's metric table, agrees
        best = self.plot_tune.read_metrics(self.single / "best.csv")
        self.assertEqual(values[-1], best["tracking.x.ISE"])

    def test_a_marked_point_beside_the_front(self):
        metrics = self.dir / "point.csv"
        metrics.write_text(run(QUADSIM, SOURCE / "configs" / "case3.yaml", "--set",
                               "simulation.duration=0.5", "--no-trajectory", "-o",
                               self.dir / "point.h5", "--format", "csv").stdout)
        out = self.dir / "marked"
        run(*script("plot_tune.py"), self.front, "-o", out, "--point", f"sign={metrics}")
        self.assert_image(out / "front.png", (720, 540))

    def test_a_point_without_the_objectives_is_refused(self):
        metrics = self.dir / "other.csv"
        metrics.write_text("table,name,metric,value\ntracking,z,ISE,1.0\n")
        completed = run(*script("plot_tune.py"), self.front, "-o", self.dir / "refused",
                        "--point", f"other={metrics}", expect=1)
        self.assertIn("--point other: no tracking.x.ISE or control.ux.total_variation",
                      completed.stderr)
        completed = run(*script("plot_tune.py"), self.front, "--point", str(metrics), expect=1)
        self.assertIn("expected LABEL=METRICS.csv", completed.stderr)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    QUADSIM, SOURCE = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    unittest.main(argv=[sys.argv[0], *sys.argv[3:]], verbosity=2)
