"""The sil: loader's input checks: every bad library is one FirmwareError naming the path and
what is wrong, before any scenario runs; and the pieces it is made of (ELF reading, the cdef
from the header, sanitizer reports, the step timeout)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
from conftest import BuildFixture

from bench.canbus import BenchClock
from bench.canbus.binding import load_binding
from bench.device import load_device
from bench.firmware import FirmwareContext, FirmwareError, make_firmware
from bench.firmware.sil import (
    API_VERSION,
    DEFAULT_STEP_TIMEOUT_S,
    TIMEOUT_ENV,
    header_path,
    read_elf,
    sanitizer_report,
    step_timeout_s,
)
from bench.firmware.sil_host import cdef_of
from bench.rig import unique_virtual_channel


def _ctx() -> FirmwareContext:
    return FirmwareContext(
        unique_virtual_channel("sil"), BenchClock(), load_binding(), load_device()
    )


def _load_error(spec: str) -> str:
    with pytest.raises(FirmwareError) as info:
        fw = make_firmware(spec, _ctx())
        fw.close()
    text = str(info.value)
    assert "\n" not in text, "one line"
    return text


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    missing = tmp_path / "libnothere.so"
    msg = _load_error(f"sil:{missing}")
    assert f"sil:{missing}" in msg and "no such file" in msg


def test_a_directory_is_not_a_library(tmp_path: Path) -> None:
    assert "is not a file" in _load_error(f"sil:{tmp_path}")


def test_a_text_file_is_not_an_elf_file(tmp_path: Path) -> None:
    bogus = tmp_path / "libfw.so"
    bogus.write_text("not a library\n")
    msg = _load_error(f"sil:{bogus}")
    assert str(bogus) in msg and "not an ELF file" in msg


def test_an_object_file_and_an_executable_are_not_shared_libraries(tmp_path: Path) -> None:
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler")
    src = tmp_path / "main.c"
    src.write_text("int main(void) { return 0; }\n")
    obj, exe = tmp_path / "main.o", tmp_path / "main"
    subprocess.run([cc, "-c", str(src), "-o", str(obj)], check=True)
    subprocess.run([cc, str(src), "-o", str(exe)], check=True)
    assert "is a relocatable object, not a shared library" in _load_error(f"sil:{obj}")
    assert "is an executable, not a shared library (link it with -shared)" in _load_error(
        f"sil:{exe}"
    )


def test_a_library_missing_a_symbol_names_it(build_fixture: BuildFixture) -> None:
    lib = build_fixture("no_tx", "-DNO_TX")
    msg = _load_error(f"sil:{lib}")
    assert str(lib) in msg and "does not export bench_fw_tx (see bench_fw.h)" in msg


def test_an_api_version_mismatch_says_both_versions(build_fixture: BuildFixture) -> None:
    lib = build_fixture("api99", "-DAPI=99")
    msg = _load_error(f"sil:{lib}")
    assert f"API version 99, the bench speaks {API_VERSION}" in msg


def test_init_returning_non_zero_refuses_to_start(build_fixture: BuildFixture) -> None:
    lib = build_fixture("init7", "-DINIT_RC=7")
    assert "bench_fw_init() returned 7" in _load_error(f"sil:{lib}")


def test_unknown_features_are_named(build_fixture: BuildFixture) -> None:
    lib = build_fixture("teleport", '-DFEATURES="passive_sync,teleport"')
    msg = _load_error(f"sil:{lib}")
    assert "unknown features teleport (known: passive_sync," in msg


def test_a_good_library_reports_its_period_and_features(build_fixture: BuildFixture) -> None:
    lib = build_fixture("fine", '-DFEATURES="passive_sync,rom"')
    fw = make_firmware(f"sil:{lib}", _ctx())
    try:
        assert fw.lockstep and fw.period_s == pytest.approx(0.005)
        assert fw.features == {"passive_sync", "rom"}
        assert fw.died() is None
        fw.step()
    finally:
        fw.close()
        fw.close()  # idempotent


def test_the_elf_reader_finds_the_sanitizer_runtime(build_fixture: BuildFixture) -> None:
    plain = read_elf(build_fixture("fine", '-DFEATURES="passive_sync,rom"'))
    assert plain.kind == "shared library"
    assert not any("asan" in n for n in plain.needed)
    asan = read_elf(build_fixture("asan", "-DFAULT=3", "-fsanitize=address"))
    assert any("asan" in n for n in asan.needed), asan.needed


def test_the_loader_speaks_the_headers_api_version() -> None:
    m = re.search(r"#define BENCH_FW_API_VERSION (\d+)", header_path().read_text())
    assert m is not None and int(m.group(1)) == API_VERSION


def test_the_cdef_is_read_from_the_header_itself() -> None:
    import cffi

    ffi = cffi.FFI()
    ffi.cdef(cdef_of(header_path().read_text()))
    assert ffi.sizeof("struct bench_can_frame") == 16, "the layout of struct can_frame"
    assert ffi.offsetof("struct bench_can_frame", "data") == 8
    assert "bench_fw_step" in cdef_of(header_path().read_text())


@pytest.mark.parametrize(
    ("output", "report"),
    [
        (
            "==9==ERROR: AddressSanitizer: heap-buffer-overflow on address 0x60 at pc 0x7f bp 0x1\n"
            "SUMMARY: AddressSanitizer: heap-buffer-overflow /fw.c:12 in bench_fw_step\n",
            "AddressSanitizer: heap-buffer-overflow on address 0x60 (/fw.c:12 in bench_fw_step)",
        ),
        (
            "fw.c:61:19: runtime error: signed integer overflow: 2147483647 + 1 cannot be "
            "represented in type 'int'\n",
            "UndefinedBehaviorSanitizer: signed integer overflow: 2147483647 + 1 cannot be "
            "represented in type 'int' (fw.c:61:19)",
        ),
        ("bench: loading x.so\nsome printf of the firmware\n", None),
    ],
)
def test_a_sanitizer_report_is_cut_to_its_first_line(output: str, report: str | None) -> None:
    assert sanitizer_report(output) == report


def test_the_step_timeout_comes_from_the_environment(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(TIMEOUT_ENV, raising=False)
    assert step_timeout_s() == DEFAULT_STEP_TIMEOUT_S
    monkeypatch.setenv(TIMEOUT_ENV, "0.5")
    assert step_timeout_s() == 0.5
    monkeypatch.setenv(TIMEOUT_ENV, "soon")
    with pytest.raises(FirmwareError, match=f"{TIMEOUT_ENV}='soon': expected a number"):
        step_timeout_s()
