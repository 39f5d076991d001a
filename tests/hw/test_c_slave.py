"""The C core of spatial10's slave board against the Python slave (``Spatial10Slave``).

The portable core (spatial10/firmware_c/slave_core.c) is compiled for this machine and
driven through :class:`biped.robots.spatial10.c_slave.CSlave`. Both slaves hear the same bus
messages and read the same ADC codes; the codes come from each joint's own sampled model
driven by the Python slave's voltages (a closed loop, so the servo works in its range
rather than against its bounds), with ADC noise, reference steps, lost, corrupted and
foreign messages, brake broadcasts and stalls past the slave's watchdog. The status answers
must be equal byte for byte, the voltages within 1e-9 V in double (numpy's dot products sum
in another order than the core's) and the PWM duty counts equal. The 32-bit-float build (what
a PIC18 compiler gives) is held to its own measured bound.
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from biped.actuation.sensors import Potentiometer
from biped.hw.c_build import CFirmwareBuildError, CompilerNotFoundError, find_compiler
from biped.hw.crc import crc8 as python_crc8
from biped.hw.virtual import VirtualBench
from biped.robots.spatial10 import Spatial10Params
from biped.robots.spatial10.c_slave import (
    BRIDGE_V,
    PWM_FULL,
    SOURCE_DIR,
    CSlave,
    build_library,
    crc8,
    designs_c_source,
    load_library,
    pwm_duty,
)
from biped.robots.spatial10.emulator import Spatial10Emulator
from biped.robots.spatial10.firmware import Spatial10Slave
from biped.robots.spatial10.gait import Spatial10GaitParams, plan_walk
from biped.robots.spatial10.params import shipped_parameters
from biped.robots.spatial10.program import run_spatial10
from biped.robots.spatial10.protocol import (
    CMD_BRAKE,
    GENERAL_CALL,
    SLAVES,
    SlaveGroup,
    encode_slave_refs,
)
from biped.robots.spatial10.servo import spatial10_servo_designs

DOUBLE_TOLERANCE_V = 1e-9
FLOAT_TOLERANCE_V = 0.05
FLOAT_DUTY_COUNTS = 2


def _potentiometer() -> Potentiometer:
    return Potentiometer.from_section(shipped_parameters().section("potentiometer"))


@pytest.fixture
def c_core() -> None:
    """Skip where the core cannot be built: no C compiler."""
    try:
        load_library("double")
        load_library("float")
    except CompilerNotFoundError as error:
        pytest.skip(f"no C compiler: {error}")


# --- the CRC, the build, the ADC and the PWM -------------------------------------------------


@pytest.mark.usefixtures("c_core")
def test_crc8_equals_the_bus_crc() -> None:
    rng = np.random.default_rng(28)
    for byte in range(256):
        assert crc8(bytes((byte,))) == python_crc8(bytes((byte,)))
    for _ in range(200):
        data = rng.integers(0, 256, int(rng.integers(0, 40))).astype(np.uint8).tobytes()
        assert crc8(data) == python_crc8(data)
        assert crc8(data, 0x00) == python_crc8(data, 0x00)


@pytest.mark.usefixtures("c_core")
def test_library_is_cached_by_hash_and_written_atomically(tmp_path: Path) -> None:
    first = build_library("double", cache_dir=tmp_path)
    stamp = first.stat().st_mtime_ns
    again = build_library("double", cache_dir=tmp_path)
    assert again == first and again.stat().st_mtime_ns == stamp  # not rebuilt
    single = build_library("float", cache_dir=tmp_path)
    assert re.fullmatch(r"libslave_core-double-[0-9a-f]{16}\.so", first.name)
    assert re.fullmatch(r"libslave_core-float-[0-9a-f]{16}\.so", single.name)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted((first.name, single.name))
    false = shutil.which("false")
    assert false is not None
    with pytest.raises(CFirmwareBuildError) as caught:
        build_library(cache_dir=tmp_path / "failing", compiler=false)
    assert "slave_core.c" in str(caught.value)
    assert list((tmp_path / "failing").iterdir()) == []


def test_no_compiler_is_a_clear_error(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    with pytest.raises(CompilerNotFoundError, match="apt-get install gcc"):
        build_library("double", cache_dir=tmp_path / "cache")
    assert not (tmp_path / "cache").exists()


def test_unknown_arithmetic_is_refused() -> None:
    with pytest.raises(ValueError, match="real"):
        build_library("half")


@pytest.mark.usefixtures("c_core")
def test_core_is_clean_c99_in_double_and_float(tmp_path: Path) -> None:
    cc = find_compiler()
    for real in ("double", "float"):
        command = [
            cc,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-pedantic",
            "-Wconversion",
            "-Werror",
            f"-DSLAVE_REAL={real}",
            "-c",
            "-o",
            str(tmp_path / f"{real}.o"),
            str(SOURCE_DIR / "slave_core.c"),
        ]
        subprocess.run(command, check=True)


@pytest.mark.usefixtures("c_core")
def test_adc_codes_give_the_python_angles_exactly() -> None:
    pot = _potentiometer()
    slave = CSlave(SLAVES[0], pot, 1e-3)
    codes = np.arange(pot.codes + 1)
    assert [slave.angle(int(c)) for c in codes] == pot.angle(codes).tolist()
    assert slave.angle(0) == pytest.approx(-math.radians(150.0), abs=1e-15)
    assert slave.angle(pot.codes) == pytest.approx(math.radians(150.0), abs=1e-15)


def test_pwm_duty_is_locked_antiphase() -> None:
    assert pwm_duty(0.0) == PWM_FULL // 2 == 1000
    assert pwm_duty(BRIDGE_V) == PWM_FULL and pwm_duty(-BRIDGE_V) == 0
    assert pwm_duty(12.0) == 1500 and pwm_duty(-12.0) == 500
    assert pwm_duty(0.012) == 1001  # half a count rounds up: 1000.5 -> 1001
    assert pwm_duty(100.0) == PWM_FULL and pwm_duty(-100.0) == 0


@pytest.mark.usefixtures("c_core")
def test_bad_groups_are_refused() -> None:
    pot = _potentiometer()
    with pytest.raises(ValueError, match="joints"):
        CSlave(SlaveGroup(0x13, (0, 1, 2, 3, 4)), pot, 1e-3)
    with pytest.raises(ValueError, match="designs"):
        CSlave(SLAVES[1], pot, 1e-3, spatial10_servo_designs("thesis", 1e-3)[:2])
    with pytest.raises(ValueError, match="group"):
        CSlave(SlaveGroup(0x13, (0, 10)), pot, 1e-3)
    slave = CSlave(SLAVES[1], pot, 1e-3)
    with pytest.raises(ValueError, match="codes"):
        slave.control(np.array([1, 2]))
    with pytest.raises(ValueError, match="codes"):
        slave.control(np.array([1, 2, -1]))


# --- the slave, randomized, against the Python slave ------------------------------------------


def _junk(rng: np.random.Generator) -> bytes:
    """A general-call message that is not a good broadcast."""
    kind = int(rng.integers(0, 4))
    if kind == 0:  # a broadcast with one bit flipped
        good = bytearray(encode_slave_refs(0, list(rng.uniform(-1, 1, 10))))
        good[int(rng.integers(0, 25))] ^= 1 << int(rng.integers(0, 8))
        return bytes(good)
    if kind == 1:  # a brake broadcast, of any length (the slave brakes on its command byte)
        return bytes((GENERAL_CALL << 1, CMD_BRAKE)) + bytes(int(rng.integers(0, 4)))
    if kind == 2:  # a broadcast cut short
        return encode_slave_refs(0, list(rng.uniform(-1, 1, 10)))[: int(rng.integers(0, 25))]
    return rng.integers(0, 256, int(rng.integers(0, 30))).astype(np.uint8).tobytes()


def _run(design_kind: str, group: SlaveGroup, samples: int, seed: int) -> dict[str, float | int]:
    """Python slave, C double and C float cores on one closed loop; the figures."""
    pot = _potentiometer()
    designs = [spatial10_servo_designs(design_kind, 1e-3)[j] for j in group.joints]
    python = Spatial10Slave(group, pot, 1e-3, designs)
    core = CSlave(group, pot, 1e-3, designs)
    single = CSlave(group, pot, 1e-3, designs, real="float")
    slaves: tuple[Spatial10Slave | CSlave, ...] = (python, core, single)
    rng = np.random.default_rng(seed)
    k = len(group.joints)
    x = np.zeros((k, 3))
    x[:, 0] = rng.uniform(-0.6, 0.6, k)
    ref = x[:, 0].copy()
    refs = np.zeros(10)
    stall = 0
    seen = {"double_v": 0.0, "float_v": 0.0, "float_duty": 0, "driven": 0, "braked": 0}
    seen |= {"bounded": 0, "statuses": 0, "junk": 0, "stalls": 0}
    for t in range(samples):
        if t % 400 == 0:
            ref = np.clip(ref + rng.uniform(-0.4, 0.4, k), -1.2, 1.2)
        refs[list(group.joints)] = ref
        if stall:
            stall -= 1
        elif rng.random() < 0.002:
            stall = int(rng.integers(5, 30))  # past the 10-sample watchdog, or not
            seen["stalls"] += 1
        elif rng.random() > 0.03:  # 3 % of the broadcasts lost
            message = encode_slave_refs(t, list(refs))
            for slave in slaves:
                slave.hear(message)
        if rng.random() < 0.01:
            junk = _junk(rng)
            seen["junk"] += 1
            for slave in slaves:
                slave.hear(junk)
        codes = np.clip(pot.code(x[:, 0]) + rng.integers(-1, 2, k), 0, pot.codes)
        volts = [slave.control(codes) for slave in slaves]
        seen["double_v"] = max(seen["double_v"], float(np.abs(volts[0] - volts[1]).max()))
        seen["float_v"] = max(seen["float_v"], float(np.abs(volts[0] - volts[2]).max()))
        duties = [pwm_duty(float(v)) for v in volts[0]]
        assert list(core.duties) == duties, t
        seen["float_duty"] = max(
            seen["float_duty"], max(abs(a - b) for a, b in zip(single.duties, duties, strict=True))
        )
        if np.any(volts[0] != 0.0):
            seen["driven"] += 1
        else:
            seen["braked"] += 1
        seen["bounded"] += int((np.abs(volts[0]) >= BRIDGE_V).sum())
        if t % 3 == 0:
            answers = {slave.status(codes) for slave in slaves}
            assert len(answers) == 1, (t, answers)
            seen["statuses"] += 1
        assert core.bad_messages == single.bad_messages == python.bad_messages
        for i, design in enumerate(designs):  # the joint as the servo's own model
            obs = design.observer
            x[i] = obs.phi @ x[i] + obs.gamma * float(volts[0][i])
    return seen


@pytest.mark.usefixtures("c_core")
@pytest.mark.parametrize("design_kind", ["thesis", "geared"])
@pytest.mark.parametrize("slave", range(len(SLAVES)))
def test_core_equals_the_python_slave(design_kind: str, slave: int) -> None:
    seen = _run(design_kind, SLAVES[slave], 6000, seed=100 * slave + len(design_kind))
    assert seen["double_v"] <= DOUBLE_TOLERANCE_V
    assert seen["float_v"] <= FLOAT_TOLERANCE_V
    assert seen["float_duty"] <= FLOAT_DUTY_COUNTS
    # The run covers what it claims: driven and braked samples, stalls, junk, the bound.
    assert seen["driven"] > 4000 and seen["braked"] > 10
    assert seen["stalls"] >= 3 and seen["junk"] >= 30 and seen["statuses"] == 2000
    if design_kind == "geared":
        assert seen["bounded"] > 0  # its reference steps drive the bridge to its bound


# --- the slaves of a walk: the PC program, the master, the plant, in virtual time -----------


class _Tee:
    """A slave on the master's bus that is both the Python slave (which drives the plant)
    and the C core, fed the same messages and codes and compared at every call."""

    def __init__(self, python: Spatial10Slave, servo: str) -> None:
        self.python = python
        self.group = python.group
        designs = spatial10_servo_designs(servo, 1e-3)
        joints = python.group.joints
        self.core = CSlave(python.group, python.potentiometer, 1e-3, [designs[j] for j in joints])
        self.calls = {"hear": 0, "brake": 0, "control": 0, "status": 0, "driven": 0}
        self.worst_v = 0.0

    @property
    def bad_messages(self) -> int:
        assert self.core.bad_messages == self.python.bad_messages
        return self.python.bad_messages

    def hear(self, message: bytes) -> None:
        self.calls["hear"] += 1
        self.python.hear(message)
        self.core.hear(message)

    def brake(self) -> None:
        self.calls["brake"] += 1
        self.python.brake()
        self.core.brake()

    def control(self, codes: np.ndarray) -> np.ndarray:
        self.calls["control"] += 1
        volts = self.python.control(codes)
        core = self.core.control(codes)
        self.worst_v = max(self.worst_v, float(np.abs(volts - core).max()))
        assert list(self.core.duties) == [pwm_duty(float(v)) for v in volts]
        self.calls["driven"] += int(np.any(volts != 0.0))
        return volts

    def status(self, codes: np.ndarray) -> bytes:
        self.calls["status"] += 1
        answer = self.python.status(codes)
        assert self.core.status(codes) == answer
        return answer


@pytest.mark.usefixtures("c_core")
def test_core_equals_the_python_slaves_over_a_walk() -> None:
    # The PC program uploads a 2-step walk (1.8 s) and walks it over the joint-level plant;
    # each slave on the master's bus is a tee of the Python slave and the C core.
    gait = Spatial10GaitParams.load(
        steps=2, step_period_s=0.6, double_support_s=0.2, hold_s=0.2, n_preview=300
    )
    walk = plan_walk(Spatial10Params.load(), gait)
    emulator = Spatial10Emulator(baud=115200, open_ptys=False)
    tees = [_Tee(slave, emulator.master.servo) for slave in emulator.master.slaves]
    emulator.master.slaves = tees  # type: ignore[assignment]
    bench = VirtualBench(emulator)
    result = run_spatial10(bench.ports[0], walk, 115200, clock=bench.clock)
    assert result.stop_reason == "completed", result.message
    for tee in tees:
        assert tee.worst_v <= DOUBLE_TOLERANCE_V
        assert tee.calls["driven"] >= walk.summary.samples - 20  # the whole walk, driven
        assert tee.calls["hear"] >= walk.summary.samples and tee.calls["brake"] >= 1
        assert tee.calls["status"] * 3 >= tee.calls["control"] - 3
    print(f"C slave vs Python over the walk: {[t.worst_v for t in tees]} V, {tees[0].calls}")


# --- the design tables the chip's build takes --------------------------------------------------

_DRIVER = r"""
#include <stdio.h>
#include <string.h>
#include "slave_core.h"
void slave_load_designs(struct slave *s);
int main(void) {
    static const uint8_t refs[4] = {REF0, REF0 + 1, REF0 + 2, REF0 + 3};
    struct slave sl; char kind; unsigned n, i, v; uint8_t message[64];
    uint16_t codes[4]; double volts[4]; uint16_t duty[4];
    if (slave_init(&sl, ADDRESS, JOINTS, refs, 10, 5.235987755982988, 0.0, 24.0, 2000))
        return 1;
    slave_load_designs(&sl);
    while (scanf(" %c %u", &kind, &n) == 2) {
        if (kind == 'H') {
            for (i = 0; i < n; ++i) { if (scanf("%u", &v) != 1) return 2; message[i] = (uint8_t)v; }
            slave_hear(&sl, message, (uint16_t)n);
        } else {
            for (i = 0; i < n; ++i) { if (scanf("%u", &v) != 1) return 2; codes[i] = (uint16_t)v; }
            slave_control(&sl, codes, volts, duty);
            for (i = 0; i < n; ++i) printf("%.17g %u ", volts[i], duty[i]);
            printf("\n");
        }
    }
    return 0;
}
"""


@pytest.mark.usefixtures("c_core")
@pytest.mark.parametrize(("servo", "slave"), [("thesis", 0), ("geared", 1), ("geared", 2)])
def test_generated_design_tables_drive_the_core_as_the_python_slave(
    servo: str, slave: int, tmp_path: Path
) -> None:
    group = SLAVES[slave]
    (tmp_path / "designs.c").write_text(designs_c_source(servo, group.address))
    (tmp_path / "driver.c").write_text(_DRIVER)
    binary = tmp_path / "driver"
    command = [
        find_compiler(),
        "-std=c99",
        "-Wall",
        "-Wextra",
        "-Werror",
        f"-I{SOURCE_DIR}",
        f"-DADDRESS={group.address}",
        f"-DJOINTS={len(group.joints)}",
        f"-DREF0={group.joints[0]}",
        "-o",
        str(binary),
        str(tmp_path / "driver.c"),
        str(tmp_path / "designs.c"),
        str(SOURCE_DIR / "slave_core.c"),
        "-lm",
    ]
    subprocess.run(command, check=True)
    pot = _potentiometer()
    python = Spatial10Slave(
        group, pot, 1e-3, [spatial10_servo_designs(servo, 1e-3)[j] for j in group.joints]
    )
    rng = np.random.default_rng(slave)
    lines, expected = [], []
    codes = pot.code(np.zeros(len(group.joints)))
    for t in range(600):
        if t % 2 == 0 and not 200 <= t < 230:  # a stall past the watchdog at 200
            message = encode_slave_refs(t, list(rng.uniform(-0.05, 0.05, 10)))
            python.hear(message)
            lines.append(f"H {len(message)} " + " ".join(map(str, message)))
        codes = np.clip(codes + rng.integers(-1, 2, len(codes)), 0, pot.codes)
        lines.append(f"C {len(codes)} " + " ".join(map(str, codes)))
        expected.append(python.control(codes))
    out = subprocess.run(
        [str(binary)], input="\n".join(lines), capture_output=True, text=True, check=True
    ).stdout.split("\n")
    worst = 0.0
    for row, volts in zip(out, expected, strict=False):
        fields = row.split()
        got = np.array([float(v) for v in fields[0::2]])
        assert [int(d) for d in fields[1::2]] == [pwm_duty(float(v)) for v in volts]
        worst = max(worst, float(np.abs(got - volts).max()))
    assert len([r for r in out if r]) == len(expected)
    assert worst <= DOUBLE_TOLERANCE_V
    assert sum(bool(np.any(v != 0)) for v in expected) > 500  # driven, not only braked
    with pytest.raises(ValueError, match="address"):
        designs_c_source(servo, 0x13)
