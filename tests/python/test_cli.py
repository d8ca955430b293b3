"""The `ppj` command line, run as a real subprocess (the installed console script)."""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.metadata
import json
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

import ppj
from ppj import cli


@pytest.fixture
def run(ppj_command, clean_env):
    def run(*args: str, env: dict[str, str] | None = None, check: bool = True) -> subprocess.CompletedProcess[bytes]:
        result = subprocess.run(
            [ppj_command, *args], env={**clean_env, **(env or {})}, capture_output=True, timeout=120
        )
        if check:
            assert result.returncode == 0, result.stderr.decode()
            assert result.stderr == b"", result.stderr.decode()
        return result

    return run


def assert_one_line_error(result: subprocess.CompletedProcess[bytes], pattern: str, status: int = 2) -> None:
    stderr = result.stderr.decode()
    assert result.returncode == status, stderr
    assert result.stdout == b""
    assert stderr.endswith("\n")
    assert stderr.count("\n") == 1, stderr
    assert "Traceback" not in stderr
    assert stderr.startswith("ppj")
    import re

    assert re.search(pattern, stderr), stderr


def parse_csv(text: str, dtype: str) -> np.ndarray:
    lines = text.splitlines()
    assert lines[0] == "x,y"
    kind = np.dtype(dtype).type
    return np.array([[kind(v) for v in line.split(",")] for line in lines[1:]], dtype=dtype).reshape(-1, 2)


@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
def test_generate_stdout_csv(run, dtype) -> None:
    result = run("generate", "300", "--seed", str(0xDEADBEEFCAFEF00D), "--offset", "12", "--dtype", dtype)
    got = parse_csv(result.stdout.decode(), dtype)
    assert np.array_equal(got, ppj.generate(300, 0xDEADBEEFCAFEF00D, offset=12, dtype=dtype))


def test_generate_csv_uses_shortest_float32_text(run) -> None:
    text = run("generate", "2000", "-s", "5").stdout.decode()
    values = ppj.generate(2000, 5)
    expected = "x,y\n" + "".join(f"{x!s},{y!s}\n" for x, y in zip(values[:, 0], values[:, 1], strict=True))
    assert text == expected  # numpy's shortest round-trip repr of each float32


@pytest.mark.parametrize("dtype", ["float32", "float64", "uint32"])
@pytest.mark.parametrize("suffix", ["npy", "bin", "csv", "json"])
def test_generate_files(run, tmp_path, suffix, dtype) -> None:
    path = tmp_path / f"samples.{suffix}"
    result = run("generate", "1234", "--seed", "7", "--offset", "99", "--dtype", dtype, "-o", str(path))
    assert result.stdout == b""
    expected = ppj.generate(1234, 7, offset=99, dtype=dtype)
    if suffix == "npy":
        got = np.load(path)
        assert got.dtype == expected.dtype
    elif suffix == "bin":
        got = np.fromfile(path, dtype=np.dtype(dtype).newbyteorder("<")).reshape(-1, 2)
        assert path.stat().st_size == expected.nbytes
    elif suffix == "csv":
        got = parse_csv(path.read_text(), dtype)
    else:
        document = json.loads(path.read_text())
        assert {k: document[k] for k in ("algorithm", "seed", "offset", "count", "dtype")} == {
            "algorithm": "pj-1",
            "seed": 7,
            "offset": 99,
            "count": 1234,
            "dtype": dtype,
        }
        # The shortest text that round-trips in the dtype: parsed (as a double) and cast back to
        # the dtype, each number is exactly the value returned.
        got = np.array(document["samples"], dtype=np.float64).astype(dtype)
    assert np.array_equal(got, expected)


def test_generate_format_flag_and_stdout_binary(run, tmp_path) -> None:
    path = tmp_path / "data.out"
    run("generate", "10", "-s", "3", "-o", str(path), "--format", "json")
    assert json.loads(path.read_text())["count"] == 10
    result = run("generate", "10", "-s", "3", "--dtype", "uint32", "--format", "bin")
    assert np.array_equal(np.frombuffer(result.stdout, "<u4").reshape(10, 2), ppj.generate(10, 3, dtype="uint32"))
    result = run("generate", "10", "-s", "3", "--format", "npy")
    assert result.stdout.startswith(b"\x93NUMPY")
    result = run("generate", "3", "--format", "json", "-o", "-")
    samples = np.array(json.loads(result.stdout)["samples"], dtype=np.float64).astype(np.float32)
    assert np.array_equal(samples, ppj.generate(3))


def test_generate_zero(run) -> None:
    assert run("generate", "0").stdout == b"x,y\n"
    assert json.loads(run("generate", "0", "--format", "json").stdout)["samples"] == []


def test_generate_every_backend(run, available_backends) -> None:
    outputs = {b: run("generate", "500", "-s", "1", "-b", b, "-d", "uint32").stdout for b in available_backends}
    assert len(set(outputs.values())) == 1


def test_generate_to_a_closed_pipe(ppj_command, clean_env) -> None:
    # `ppj generate ... | head -1`: the reader goes away; no traceback, no error message.
    result = subprocess.run(
        f"'{ppj_command}' generate 1000000 | head -c 10 > /dev/null; echo ${{PIPESTATUS[0]}}",
        shell=True,
        executable="/bin/bash",
        env=clean_env,
        capture_output=True,
        timeout=120,
    )
    assert b"Traceback" not in result.stderr
    assert result.stderr == b""
    assert result.stdout == b"0\n"  # the exit status of ppj


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        # Integers are decimal digits only (ppj.integers, the grammar of the HTTP service too).
        (
            ["generate", "-1"],
            r"^ppj generate: error: count must be an integer in 0\.\.4294967296 \(decimal digits only\), got '-1'$",
        ),
        (
            ["generate", "4294967297"],
            r"^ppj generate: error: count must be an integer in 0\.\.4294967296, got 4294967297$",
        ),
        (
            ["generate", "1.5"],
            r"^ppj generate: error: count must be an integer in 0\.\.4294967296 \(decimal digits only\), got '1\.5'$",
        ),
        (["generate", "ten"], r"count must be an integer in 0\.\.4294967296 \(decimal digits only\), got 'ten'$"),
        (["generate"], r"the following arguments are required: COUNT"),
        (
            ["generate", "4", "--seed", "-1"],
            r"^ppj generate: error: --seed must be an integer in 0\.\.18446744073709551615 "
            r"\(decimal digits only\), got '-1'$",
        ),
        (
            ["generate", "4", "--seed", str(1 << 64)],
            r"^ppj generate: error: --seed must be an integer in 0\.\.18446744073709551615, got 18446744073709551616$",
        ),
        (["generate", "4", "--offset", "4294967295"], r"offset \+ count must be at most 4294967296 \(2\^32\)"),
        (["generate", "4", "--dtype", "int8"], r"argument --dtype/-d: invalid choice: 'int8'"),
        (["generate", "4", "--backend", "gpu"], r"argument --backend/-b: invalid choice: 'gpu'"),
        (["generate", "4", "-o", "samples.txt"], r"cannot tell the format of 'samples\.txt' from its suffix"),
        (["generate", "4", "--format", "xml"], r"argument --format/-f: invalid choice: 'xml'"),
        (["generate", "4", "--bogus"], r"unrecognized arguments: --bogus"),
        (["frobnicate"], r"^ppj: error: argument COMMAND: invalid choice: 'frobnicate'"),
        (["plot", "100"], r"the following arguments are required: --output/-o"),
        (["plot", "0", "-o", "x.png"], r"^ppj plot: error: count must be an integer in 1\.\.1048576, got 0$"),
        (
            ["plot", "1048577", "-o", "x.png"],
            r"^ppj plot: error: count must be an integer in 1\.\.1048576, got 1048577$",
        ),
        (["plot", "100", "-o", "x.jpg"], r"-o must end in \.png; got 'x\.jpg'"),
        (
            ["plot", "100", "--grid", "11", "-o", "x.png"],
            r"^ppj plot: error: --grid must be an integer in 0\.\.10, got 11$",
        ),
        (
            ["plot", "100", "--seed", "-5", "-o", "x.png"],
            r"^ppj plot: error: --seed must be an integer in 0\.\.18446744073709551615 "
            r"\(decimal digits only\), got '-5'$",
        ),
        (
            ["plot", "100", "--size", "63", "-o", "x.png"],
            r"^ppj plot: error: --size must be an integer in 64\.\.8192, got 63$",
        ),
        (["plot", "100", "--size", "0x100", "-o", "x.png"], r"--size must be an integer in 64\.\.8192 \(decimal"),
    ],
)
def test_usage_errors(run, tmp_path, args, pattern) -> None:
    assert_one_line_error(run(*args, check=False), pattern, status=2)


@pytest.mark.parametrize("text", ["0x10", "0b10000", "0o20", "1_6", "+16", " 16", "16 ", "1e1", "١٦", "16.0", ""])
@pytest.mark.parametrize("flag", ["--seed", "--offset", "count"])
def test_integers_are_decimal_digits_only(run, flag, text) -> None:
    # The grammar of the HTTP service (docs/HTTP.md): 16 is "16" and nothing else.
    args = ["generate", text] if flag == "count" else ["generate", "4", flag, text]
    result = run(*args, check=False)
    assert_one_line_error(
        result, rf"^ppj generate: error: {flag} must be an integer in 0\.\.\d+ \(decimal digits only\), got "
    )
    assert repr(text) in result.stderr.decode()


def test_integers_with_leading_zeros_and_at_the_limits(run) -> None:
    expected = ppj.generate(3, 16, offset=2, dtype="uint32")
    result = run("generate", "003", "--seed", "0016", "--offset", "02", "-d", "uint32")
    assert np.array_equal(parse_csv(result.stdout.decode(), "uint32"), expected)
    top = run("generate", "1", "--seed", str((1 << 64) - 1), "--offset", str((1 << 32) - 1), "-d", "uint32")
    last = ppj.generate(1, (1 << 64) - 1, offset=(1 << 32) - 1, dtype="uint32")
    assert np.array_equal(parse_csv(top.stdout.decode(), "uint32"), last)


def test_unwritable_output(run, tmp_path) -> None:
    result = run("generate", "4", "-o", str(tmp_path / "missing" / "x.npy"), check=False)
    assert_one_line_error(result, r"^ppj generate: error: .*missing/x\.npy: No such file or directory$", status=1)


def test_vulkan_unavailable(run) -> None:
    env = {"VK_ICD_FILENAMES": "/nonexistent", "VK_DRIVER_FILES": "/nonexistent"}
    result = run("generate", "4", "--backend", "vulkan", env=env, check=False)
    assert_one_line_error(result, r"^ppj generate: error: backend 'vulkan' is not available: ", status=1)
    assert run("generate", "4", env=env).stdout.startswith(b"x,y\n")


def test_info(run) -> None:
    text = run("info").stdout.decode()
    assert text.startswith(f"ppj {ppj.__version__}, algorithm pj-1\n")
    for backend in ppj.backends():
        line = next(line for line in text.splitlines() if line.split()[0] == backend["name"])
        assert (backend["device"] or backend["reason"]) in line
    document = json.loads(run("info", "--json").stdout)
    assert document["version"] == ppj.__version__
    assert document["algorithm"] == "pj-1"
    assert [b["name"] for b in document["backends"]] == ["cpu-reference", "cpu", "vulkan", "auto"]


def test_version_and_help(run) -> None:
    assert run("--version").stdout.decode().strip() == f"ppj {ppj.__version__} (pj-1)"
    help_text = run("--help").stdout.decode()
    for command in ("generate", "info", "plot", "serve", "bench"):
        assert command in help_text
    assert "--grid" in run("plot", "--help").stdout.decode()
    no_command = run(check=False)
    assert no_command.returncode == 2
    assert b"usage: ppj" in no_command.stderr


def test_python_dash_m(clean_env) -> None:
    result = subprocess.run(
        [sys.executable, "-m", "ppj", "generate", "2", "-d", "uint32"], env=clean_env, capture_output=True, timeout=60
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.decode().splitlines()[1] == "{},{}".format(*ppj.generate(2, dtype="uint32")[0])


@pytest.mark.parametrize("grid", [None, 0, 3])
def test_plot_writes_a_png(run, tmp_path, grid) -> None:
    from matplotlib.image import imread

    path = tmp_path / "plot.png"
    args = ["plot", "256", "--seed", "3", "--size", "300", "-o", str(path)]
    if grid is not None:
        args += ["--grid", str(grid)]
    run(*args)
    assert path.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    image = imread(path)
    assert image.shape[:2] == (300, 300)
    gray = image[..., :3].mean(axis=2)
    assert (gray < 0.2).sum() > 256  # the points are drawn (black)
    assert (gray > 0.9).mean() > 0.5  # on a white background


def test_plot_grid_is_drawn(run, tmp_path) -> None:
    from matplotlib.image import imread

    plain, gridded = tmp_path / "plain.png", tmp_path / "grid.png"
    run("plot", "16", "--size", "200", "-o", str(plain))
    run("plot", "16", "--size", "200", "--grid", "2", "-o", str(gridded))
    a, b = imread(plain)[..., :3].mean(axis=2), imread(gridded)[..., :3].mean(axis=2)
    # The grid adds gray lines: many pixels neither white nor black appear.
    assert ((b > 0.4) & (b < 0.9)).sum() > ((a > 0.4) & (a < 0.9)).sum() + 200


def test_delegation_forwards_arguments(monkeypatch, capsys) -> None:
    calls = []
    for package in ("ppj_service", "ppj_bench"):
        module = types.ModuleType(package)
        module.main = lambda argv, package=package: calls.append((package, argv)) or 3
        monkeypatch.setitem(sys.modules, package, module)
    assert cli.main(["serve", "--port", "9000", "--help"]) == 3
    assert cli.main(["bench", "--json", "x.json"]) == 3
    assert calls == [("ppj_service", ["--port", "9000", "--help"]), ("ppj_bench", ["--json", "x.json"])]


def test_delegation_errors(monkeypatch, capsys, tmp_path) -> None:
    empty = types.ModuleType("ppj_service")  # no main()
    monkeypatch.setitem(sys.modules, "ppj_service", empty)
    assert cli.main(["serve"]) == 1
    error = capsys.readouterr().err
    assert error == "ppj serve: error: 'ppj serve' is not available: the package ppj_service has no main()\n"

    # A ppj_service whose import needs a module that is not installed, found ahead of the installed one.
    (tmp_path / "ppj_service").mkdir()
    (tmp_path / "ppj_service" / "__init__.py").write_text(
        "from uvicorn.config import Config\n\ndef main(argv):\n    return 0\n"
    )

    class _Here(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path, target=None):
            return importlib.machinery.PathFinder.find_spec(name, [str(tmp_path)]) if name == "ppj_service" else None

    monkeypatch.setattr(sys, "meta_path", [_Here(), *sys.meta_path])
    monkeypatch.delitem(sys.modules, "ppj_service")
    # Importing uvicorn.config fails (name "uvicorn.config"); the message names what pip installs, uvicorn.
    monkeypatch.setitem(sys.modules, "uvicorn", None)
    assert cli.main(["serve"]) == 1
    error = capsys.readouterr().err
    assert error == "ppj serve: error: 'ppj serve' needs the module uvicorn: pip install 'ppj[serve]'\n"

    monkeypatch.setitem(sys.modules, "ppj_bench", None)  # as if the package were not installed
    assert cli.main(["bench", "--quick"]) == 1
    error = capsys.readouterr().err
    assert error == "ppj bench: error: 'ppj bench' is not available: the package ppj_bench is not installed\n"


def test_handed_commands_are_the_entry_points_of_the_pyproject() -> None:
    # The installed metadata names the functions; cli.py reads them and imports neither package.
    entries = {e.name: e.value for e in importlib.metadata.entry_points(group=cli.COMMAND_GROUP)}
    assert entries["serve"] == "ppj_service:main"
    assert entries["bench"] == "ppj_bench:main"
    assert set(cli._handed_commands()) >= {"serve", "bench"}
    source = Path(cli.__file__).read_text(encoding="utf-8")
    assert "import ppj_service" not in source and "from ppj_service" not in source
    assert "import ppj_bench" not in source and "from ppj_bench" not in source


def test_a_command_no_package_declares(monkeypatch, capsys) -> None:
    monkeypatch.setattr(cli, "_handed_commands", dict)
    assert cli.main(["serve", "--port", "1"]) == 1
    assert capsys.readouterr().err == (
        "ppj serve: error: 'ppj serve' is not available: no installed package declares it "
        "(entry-point group ppj.commands): pip install 'ppj[serve]'\n"
    )
    assert cli.main(["bench"]) == 1
    assert "'ppj bench' is not available: no installed package declares it" in capsys.readouterr().err


def test_a_command_of_another_installed_package(monkeypatch, capsys, tmp_path) -> None:
    # A distribution on the path that declares `ppj hello` in the group: listed in --help and run with its arguments.
    (tmp_path / "hello_pkg.py").write_text(
        "import sys\n\ndef main(argv):\n    print('hello', *argv)\n    return 4\n", encoding="utf-8"
    )
    info = tmp_path / "hello_pkg-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: hello-pkg\nVersion: 1.0\n", encoding="utf-8")
    (info / "entry_points.txt").write_text("[ppj.commands]\nhello = hello_pkg:main\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert cli.main(["hello", "a", "--b"]) == 4
    assert capsys.readouterr().out == "hello a --b\n"
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    assert "hello" in capsys.readouterr().out
    # Its module gone: the message names the package, without an extra of ppj to install.
    (tmp_path / "hello_pkg.py").unlink()
    monkeypatch.delitem(sys.modules, "hello_pkg")
    importlib.invalidate_caches()
    assert cli.main(["hello"]) == 1
    assert capsys.readouterr().err == (
        "ppj hello: error: 'ppj hello' is not available: the package hello_pkg is not installed\n"
    )


def _image(path):
    from matplotlib.image import imread

    return imread(path)[..., :3]


def _png_text(path) -> dict[str, str]:
    from PIL import Image

    with Image.open(path) as image:
        return dict(image.text)


def test_plot_title_ticks_and_labels(run, tmp_path) -> None:
    path = tmp_path / "titled.png"
    run("plot", "256", "--seed", "7", "--offset", "5", "--grid", "2", "--size", "400", "-o", str(path))
    assert _png_text(path)["Title"] == "pj-1, seed 7, count 256, offset 5, grid 4x4"
    gray = _image(path).mean(axis=2)
    # Ink above the square (the title) and left of it (the 0-1 tick labels), where a bare scatter had none.
    assert (gray[:16] < 0.5).sum() > 50
    assert (gray[40:-40, :30] < 0.5).sum() > 50


@pytest.mark.parametrize("count", [256, 16384, 1 << 20])
def test_plot_dots_scale_with_the_count(run, tmp_path, count) -> None:
    path = tmp_path / f"points-{count}.png"
    run("plot", str(count), "--size", "400", "-o", str(path))
    middle = _image(path).mean(axis=2)[100:300, 100:300]  # inside the square at any layout
    ink = 1 - middle.mean()
    # Never a black square: the dots cover a share of the square that hardly depends on the count.
    assert 0.03 < ink < 0.6, ink


def test_plot_levels_colours_each_prefix_level(run, tmp_path) -> None:
    from ppj import _plot

    path = tmp_path / "levels.png"
    run("plot", "256", "--levels", "--size", "500", "-o", str(path))
    image = _image(path)

    def pixels(colour: str) -> int:
        rgb = np.array([int(colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])
        return int((np.abs(image - rgb).max(axis=2) < 0.08).sum())

    counts = [pixels(_plot.LEVEL_COLOURS[level]) for level in range(5)]  # sample 0, 1-3, 4-15, 16-63, 64-255
    assert all(c > 10 for c in counts), counts
    assert counts[4] > counts[3] > counts[1], counts  # more samples, more of their colour
    assert pixels(_plot.LEVEL_COLOURS[5]) == 0  # no level 5 among 256 samples
    plain = tmp_path / "plain.png"
    run("plot", "256", "--size", "500", "-o", str(plain))
    image = _image(plain)
    assert all(pixels(_plot.LEVEL_COLOURS[level]) == 0 for level in range(1, 5))


def test_plot_level_bounds() -> None:
    from ppj import _plot

    assert _plot.level_bounds(0, 256) == [(0, 0, 0), (1, 1, 3), (2, 4, 15), (3, 16, 63), (4, 64, 255)]
    assert _plot.level_bounds(10, 10) == [(2, 10, 15), (3, 16, 19)]
    assert [_plot.level_of(i) for i in (0, 1, 3, 4, 15, 16, 4**10 - 1, 4**10)] == [0, 1, 1, 2, 2, 3, 10, 11]


def _without(module: str, argv: list[str], env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    """`ppj ARGV` in a real process in which `module` cannot be imported (as if it were not installed)."""
    code = f"import sys; sys.modules[{module!r}] = None; from ppj.cli import main; sys.exit(main({argv!r}))"
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)


def test_plot_without_matplotlib(tmp_path, clean_env) -> None:
    result = _without("matplotlib", ["plot", "16", "-o", str(tmp_path / "x.png")], clean_env)
    assert result.returncode == 1
    assert result.stderr == "ppj plot: error: ppj plot needs matplotlib: pip install 'ppj[plot]'\n"
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize(
    ("module", "flags", "message"),
    [
        ("matplotlib", [], "matplotlib for the plots (or --no-plots)"),
        ("tqdm", [], "tqdm for the progress bar (or --no-progress)"),
        ("scipy", [], "scipy for scrambled Sobol (or --no-peers)"),
        ("scipy", ["--accuracy"], "scipy for scrambled Sobol: "),
    ],
)
def test_bench_checks_its_modules_before_it_measures(tmp_path, clean_env, module, flags, message) -> None:
    out = tmp_path / "results"
    result = _without(module, ["bench", "--quick", *flags, "--out-dir", str(out)], clean_env)
    assert result.returncode == 1, result.stderr
    lines = result.stderr.splitlines()
    assert (
        len(lines) == 1 and lines[0].startswith("ppj bench: needs ") and lines[0].endswith("pip install 'ppj[bench]'")
    )
    assert message in lines[0]
    assert not out.exists()  # nothing measured, nothing written


def test_serve_on_a_port_in_use_exits_1_at_once(run) -> None:
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = run("serve", "--port", str(port), check=False)
    assert result.returncode == 1  # docs/HTTP.md; uvicorn's own status would be 3
    stderr = result.stderr.decode()
    assert stderr == f"ppj serve: error: cannot listen on 127.0.0.1:{port}: Address already in use\n"
    assert b"startup complete" not in result.stdout + result.stderr


def test_serve_unknown_backend_lists_each_name_once(run) -> None:
    result = run("serve", "--backend", "gpu", check=False)
    assert result.returncode == 2
    line = result.stderr.decode()
    assert line.count("\n") == 1 and line.startswith("ppj serve: error: backend 'gpu': unknown; allowed: ")
    allowed = line.split("allowed: ", 1)[1].strip().split(", ")
    assert sorted(allowed) == sorted({"auto", *(b["name"] for b in ppj.backends())})


# ---- pmj02-1 and padded dimensions ----------------------------------------------------------


@pytest.mark.parametrize("algorithm", ["pmj02-1", "sobol-1"])
@pytest.mark.parametrize("suffix", ["npy", "bin", "csv", "json"])
def test_generate_algorithm_and_dimensions(run, tmp_path, suffix, algorithm) -> None:
    path = tmp_path / f"padded.{suffix}"
    args = ["generate", "300", "-s", "9", "-k", "5", "--algorithm", algorithm, "--dimensions", "3", "-o", str(path)]
    run(*args)
    expected = ppj.generate(300, 9, offset=5, algorithm=algorithm, dimensions=3)
    if suffix == "npy":
        got = np.load(path)
    elif suffix == "bin":
        got = np.fromfile(path, dtype="<f4").reshape(300, 3, 2)
    elif suffix == "csv":
        lines = path.read_text().splitlines()
        assert lines[0] == "x0,y0,x1,y1,x2,y2"
        got = np.array([[float(v) for v in line.split(",")] for line in lines[1:]]).astype(np.float32).reshape(-1, 3, 2)
    else:
        document = json.loads(path.read_text())
        assert (document["algorithm"], document["dimensions"], document["count"]) == (algorithm, 3, 300)
        got = np.array(document["samples"], dtype=np.float64).astype(np.float32)
    assert got.shape == (300, 3, 2)
    assert np.array_equal(got, expected)


def test_generate_algorithm_plain_rows(run) -> None:
    text = run("generate", "50", "-s", "2", "--algorithm", "pmj02-1", "-d", "uint32").stdout.decode()
    got = parse_csv(text, "uint32")
    assert np.array_equal(got, ppj.generate(50, 2, algorithm="pmj02-1", dtype="uint32"))
    assert not np.array_equal(got, ppj.generate(50, 2, dtype="uint32"))
    document = json.loads(run("generate", "3", "--format", "json").stdout)
    assert document["algorithm"] == "pj-1" and "dimensions" not in document


def test_generate_bad_algorithm_and_dimensions(run) -> None:
    result = run("generate", "4", "--algorithm", "sobol", check=False)
    assert_one_line_error(result, r"--algorithm.*invalid choice: 'sobol' \(choose from 'pj-1', 'pmj02-1', 'sobol-1'\)")
    for bad in ("0", "65", "-1", "2.5"):
        result = run("generate", "4", "--dimensions", bad, check=False)
        assert_one_line_error(result, r"^ppj generate: error: --dimensions .*1\.\.64")


def test_plot_algorithm(run, tmp_path) -> None:
    path = tmp_path / "pmj02.png"
    run("plot", "256", "--seed", "3", "--algorithm", "pmj02-1", "--grid", "2", "--size", "300", "-o", str(path))
    assert _png_text(path)["Title"] == "pmj02-1, seed 3, count 256, offset 0, grid 4x4"
    result = run("plot", "16", "--algorithm", "x", "-o", str(path), check=False)
    assert_one_line_error(result, r"invalid choice: 'x'")


def test_info_lists_the_algorithms(run) -> None:
    lines = run("info").stdout.decode().splitlines()
    assert lines[1] == "algorithms: pj-1, pmj02-1, sobol-1 (--algorithm; the default is pj-1)"
    document = json.loads(run("info", "--json").stdout)
    assert document["algorithms"] == ["pj-1", "pmj02-1", "sobol-1"]


def test_generate_sobol1_at_the_ends_of_the_seed_and_index_space(run) -> None:
    """sobol-1 from the command line: seed 2^64 - 1 at the last index, uint32 words as the package gives them; pair 0
    is pmj02-1's, pair 1 is not pmj02-1's padded pair 1."""
    top = str(2**64 - 1)
    args = ["generate", "8", "-s", top, "-k", str(2**32 - 8), "--algorithm", "sobol-1", "-d", "uint32"]
    text = run(*args, "--dimensions", "2").stdout.decode()
    lines = text.splitlines()
    assert lines[0] == "x0,y0,x1,y1"
    got = np.array([[int(v) for v in line.split(",")] for line in lines[1:]], dtype=np.uint32).reshape(8, 2, 2)
    want = ppj.generate(8, 2**64 - 1, offset=2**32 - 8, dtype="uint32", algorithm="sobol-1", dimensions=2)
    assert np.array_equal(got, want)
    pmj02 = ppj.generate(8, 2**64 - 1, offset=2**32 - 8, dtype="uint32", algorithm="pmj02-1", dimensions=2)
    assert np.array_equal(got[:, 0], pmj02[:, 0]) and not np.array_equal(got[:, 1], pmj02[:, 1])
    plain = parse_csv(run(*args).stdout.decode(), "uint32")
    assert np.array_equal(plain, pmj02[:, 0])
    result = run("generate", "4", "-k", str(2**32 - 3), "--algorithm", "sobol-1", check=False)
    assert result.returncode != 0 and "4294967296" in result.stderr.decode()
