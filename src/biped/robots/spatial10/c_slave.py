"""The C core of a spatial10 slave board (``firmware_c/``), run on the PC through ctypes.

``firmware_c/slave_core.c`` is the portable part of the PIC18F4431 slave program
(docs/firmware.md): the reference and brake broadcasts, the ADC code to angle, the LQ servo
with observer of §5.1 on each joint, the bridge's bound, the PWM duty and the status
answer. :func:`build_library` compiles it for this machine with the system C compiler and
:class:`CSlave` wraps it behind the interface of
:class:`biped.robots.spatial10.firmware.Spatial10Slave` (``hear``, ``brake``, ``control``,
``status``), so the tests can feed both the same bus messages and ADC codes and compare
their voltages, duties and answers.

The core computes in ``SLAVE_REAL``: ``"double"`` (the Python slave's precision) or
``"float"`` (the 32-bit floats a PIC18 compiler gives for both float and double), chosen
per build. Libraries are cached as planar6's (:mod:`biped.robots.planar6.c_firmware`): one
file per hash of the sources, compiler and flags under ``$XDG_CACHE_HOME/biped``, written
under a temporary name and renamed into place.
"""

from __future__ import annotations

import ctypes
import functools
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from biped.actuation.lq_servo import LQServoDesign
from biped.actuation.sensors import Potentiometer
from biped.errors import ValidationError
from biped.hw.c_build import CFirmwareBuildError, build_shared_library, set_prototypes
from biped.robots.spatial10.protocol import SlaveGroup
from biped.robots.spatial10.servo import spatial10_servo_designs

__all__ = [
    "BRIDGE_V",
    "PWM_FULL",
    "REALS",
    "SOURCE_DIR",
    "CSlave",
    "build_library",
    "crc8",
    "designs_c_source",
    "load_library",
    "pwm_duty",
]

Array = NDArray[np.float64]

SOURCE_DIR = Path(__file__).parent / "firmware_c"
"""The slave firmware's C sources (slave_core.c/.h, pic18f4431.c, Makefile)."""

REALS: tuple[str, ...] = ("double", "float")
"""The core's arithmetic: the Python slave's IEEE double, or a PIC18 compiler's 32-bit float."""

BRIDGE_V = 24.0
"""The bridge's voltage bound in [V] (Table 5.1's rated voltage, as the Python slave)."""

PWM_FULL = 2000
"""Duty count of 100 %: the PIC18F4431's power-control PWM at 40 MHz, edge-aligned,
PTPER = 499 (20 kHz), whose duty registers count quarter instruction cycles (assumed)."""

_SOURCES = ("slave_core.c", "slave_core.h")
_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-fPIC", "-shared")
_LIBRARY = "libslave_core"
_MAX_JOINTS = 4


def build_library(
    real: str = "double", cache_dir: Path | None = None, compiler: str | None = None
) -> Path:
    """Compile slave_core.c into a shared library, unless this version is built already.

    Args:
        real: The core's arithmetic, one of :data:`REALS`.
        cache_dir: Where the library goes; ``$XDG_CACHE_HOME/biped`` (else
            ``~/.cache/biped``) when None.
        compiler: The C compiler; :func:`biped.hw.c_build.find_compiler`'s
            when None.

    Returns:
        The library's path, named after a hash of the sources, compiler and flags.

    Raises:
        ValidationError: An unknown ``real``.
        CompilerNotFoundError: No compiler is installed.
        CFirmwareBuildError: The compiler failed, or the cache directory is not writable.
    """
    if real not in REALS:
        raise ValidationError("real", real, f"one of {list(REALS)}")
    return build_shared_library(
        f"{_LIBRARY}-{real}",
        SOURCE_DIR / "slave_core.c",
        _SOURCES,
        (*_FLAGS, f"-DSLAVE_REAL={real}"),
        ("-lm",),
        cache=cache_dir,
        compiler=compiler,
    )


@functools.cache
def load_library(real: str = "double") -> ctypes.CDLL:
    """The slave core, built if needed (:func:`build_library`), with its prototypes.

    Args:
        real: The core's arithmetic, one of :data:`REALS`.
    """
    lib = ctypes.CDLL(str(build_library(real)))
    state, u8, u16 = ctypes.c_void_p, ctypes.c_uint8, ctypes.c_uint16
    f64 = ctypes.POINTER(ctypes.c_double)
    u8p, u16p = ctypes.POINTER(ctypes.c_uint8), ctypes.POINTER(ctypes.c_uint16)
    dbl = ctypes.c_double
    prototypes: dict[str, tuple[object, list[object]]] = {
        "slave_init": (ctypes.c_int, [state, u8, u8, u8p, u8, dbl, dbl, dbl, u16]),
        "slave_set_design": (ctypes.c_int, [state, u8, f64, f64, f64, f64, f64, dbl]),
        "slave_hear": (None, [state, ctypes.c_char_p, u16]),
        "slave_brake": (None, [state]),
        "slave_control": (None, [state, u16p, f64, u16p]),
        "slave_status": (u8, [state, u16p, u8p]),
        "slave_angle": (dbl, [state, u16]),
        "slave_duty": (u16, [state, dbl]),
        "slave_bad_messages": (ctypes.c_uint32, [state]),
        "slave_crc8": (u8, [ctypes.c_char_p, u16, u8]),
        "slave_state_size": (ctypes.c_size_t, []),
        "slave_real_size": (ctypes.c_size_t, []),
    }
    set_prototypes(lib, prototypes)
    expected = 8 if real == "double" else 4
    if lib.slave_real_size() != expected:
        raise CFirmwareBuildError(["slave_real_size"], f"SLAVE_REAL is not {real}")
    return lib


def crc8(data: bytes, initial: int = 0xFF) -> int:
    """The C core's CRC-8 (to compare with :func:`biped.hw.crc.crc8`).

    Args:
        data: The bytes (at most 65535).
        initial: Register value before the first byte.

    Raises:
        ValidationError: More than 65535 bytes, or an initial value outside 0-255.
    """
    if len(data) > 0xFFFF or not 0 <= initial <= 0xFF:
        raise ValidationError("data", (len(data), initial), "<= 65535 bytes, initial 0-255")
    return int(load_library().slave_crc8(bytes(data), len(data), initial))


def pwm_duty(volts: float, bridge_v: float = BRIDGE_V, full: int = PWM_FULL) -> int:
    """The duty count the core writes for a voltage (locked antiphase: 50 % is 0 V).

    ``floor((1/2 + V / (2 bridge_v)) full + 1/2)`` within ``[0, full]``, the core's
    ``slave_duty`` in double.

    Args:
        volts: Bridge voltage in [V].
        bridge_v: The bridge's bound in [V].
        full: Duty count of 100 %.
    """
    counts = math.floor((0.5 + volts / (2.0 * bridge_v)) * full + 0.5)
    return min(max(counts, 0), full)


def designs_c_source(servo: str, address: int, sample_s: float = 1e-3) -> str:
    """C source of ``slave_load_designs`` for one slave: its joints' servo tables.

    ``pic18f4431.c`` calls it at power-up; the numbers are those the Python slave of the
    same servo design uses, written with 17 significant digits (exact in double).

    Args:
        servo: One of :data:`biped.robots.spatial10.servo.SERVO_DESIGNS`.
        address: The slave's address (:data:`biped.robots.spatial10.protocol.SLAVES`).
        sample_s: Sample time in [s].

    Raises:
        ValidationError: An unknown servo design or slave address.
    """
    from biped.robots.spatial10.protocol import SLAVES

    groups = {g.address: g for g in SLAVES}
    if address not in groups:
        raise ValidationError("address", address, f"one of {[hex(a) for a in groups]}")
    designs = spatial10_servo_designs(servo, sample_s)
    joints = groups[address].joints

    def table(name: str, rows: list[list[float]]) -> str:
        body = ",\n".join("    {" + ", ".join(f"{v:.17g}" for v in row) + "}" for row in rows)
        width = len(rows[0])
        return f"static const double {name}[{len(rows)}][{width}] = {{\n{body}\n}};\n"

    chosen = [designs[j] for j in joints]
    parts = [
        f"/* slave_load_designs for slave 0x{address:02X} (joints {list(joints)}), servo "
        f'"{servo}", T = {sample_s:g} s:\n * generated by '
        "biped.robots.spatial10.c_slave.designs_c_source. */\n",
        '#include "slave_core.h"\n\n',
        table("phi", [d.observer.phi.reshape(9).tolist() for d in chosen]),
        table("gamma", [d.observer.gamma.tolist() for d in chosen]),
        table("gain", [d.observer.gain.tolist() for d in chosen]),
        table("c_row", [d.observer.c.tolist() for d in chosen]),
        table("k_x", [d.k_x.tolist() for d in chosen]),
        table("k_e", [[d.k_e] for d in chosen]),
        "\nvoid slave_load_designs(struct slave *s)\n{\n    uint8_t i;\n",
        f"    for (i = 0; i < {len(chosen)}u; ++i)\n",
        "        (void)slave_set_design(s, i, phi[i], gamma[i], gain[i], c_row[i], k_x[i], "
        "k_e[i][0]);\n}\n",
    ]
    return "".join(parts)


class CSlave:
    """One slave board running the C core: the interface of ``Spatial10Slave``.

    Args:
        group: Address and joints (at most 4).
        potentiometer: The joints' potentiometer and ADC (at most 16 bits).
        sample_s: Sample time in [s].
        designs: One servo design per joint of the group; seed 001's (``"thesis"``) at
            every joint when None.
        real: The core's arithmetic, one of :data:`REALS`.

    Raises:
        ValidationError: Too many joints, a design count that does not match, or an ADC
            the core cannot hold.
        CompilerNotFoundError: The core is not built yet and no C compiler is installed.
    """

    def __init__(
        self,
        group: SlaveGroup,
        potentiometer: Potentiometer,
        sample_s: float,
        designs: Sequence[LQServoDesign] | None = None,
        real: str = "double",
    ) -> None:
        self.group = group
        self.potentiometer = potentiometer
        k = len(group.joints)
        if not 1 <= k <= _MAX_JOINTS:
            raise ValidationError("group joints", group.joints, f"1 to {_MAX_JOINTS} joints")
        if int(potentiometer.adc_bits) > 16:
            raise ValidationError("adc_bits", potentiometer.adc_bits, "at most 16 for the core")
        if designs is None:
            designs = spatial10_servo_designs("thesis", sample_s)[:k]
        if len(designs) != k:
            raise ValidationError("designs", len(designs), f"one per joint of the group ({k})")
        self._lib = load_library(real)
        words = (self._lib.slave_state_size() + 7) // 8
        self._state = (ctypes.c_uint64 * words)()  # 8-byte aligned
        index = (ctypes.c_uint8 * k)(*group.joints)
        failed = self._lib.slave_init(
            self._state,
            group.address,
            k,
            index,
            int(potentiometer.adc_bits),
            potentiometer.range_rad,
            potentiometer.centre_rad,
            BRIDGE_V,
            PWM_FULL,
        )
        if failed:
            raise ValidationError("group", group, "joints 0-9 of the ten references")
        for i, design in enumerate(designs):
            obs = design.observer
            arrays = (obs.phi.reshape(9), obs.gamma, obs.gain, obs.c, design.k_x)
            pointers = [np.ascontiguousarray(a, dtype=np.float64) for a in arrays]
            self._lib.slave_set_design(self._state, i, *(_doubles(p) for p in pointers), design.k_e)
        self._k = k
        self._codes = (ctypes.c_uint16 * k)()
        self._volts = (ctypes.c_double * k)()
        self._duty = (ctypes.c_uint16 * k)()
        self._answer = (ctypes.c_uint8 * (3 + 2 * _MAX_JOINTS))()
        self.duties: tuple[int, ...] = (PWM_FULL // 2,) * k
        """The PWM duty counts of the last :meth:`control` (0..:data:`PWM_FULL`)."""

    @property
    def bad_messages(self) -> int:
        """General-call messages that were neither a reference nor a brake broadcast."""
        return int(self._lib.slave_bad_messages(self._state))

    def hear(self, message: bytes) -> None:
        """A general-call message on the bus.

        Args:
            message: The bytes (at most 65535).
        """
        self._lib.slave_hear(self._state, bytes(message[:0xFFFF]), min(len(message), 0xFFFF))

    def brake(self) -> None:
        """Drop the references: 0 V from the next sample until a reference broadcast."""
        self._lib.slave_brake(self._state)

    def _load_codes(self, codes: NDArray[np.int64]) -> None:
        values = np.asarray(codes, dtype=np.int64)
        if values.shape != (self._k,) or (values < 0).any() or (values > 0xFFFF).any():
            raise ValidationError("codes", values.tolist(), f"{self._k} ADC codes 0-65535")
        for i, code in enumerate(values):
            self._codes[i] = int(code)

    def control(self, codes: NDArray[np.int64]) -> Array:
        """Voltages of its joints for this sample in [V] (0 V when braked).

        Args:
            codes: ADC codes of its joints.
        """
        self._load_codes(codes)
        self._lib.slave_control(self._state, self._codes, self._volts, self._duty)
        self.duties = tuple(int(d) for d in self._duty)
        return np.array(self._volts[:], dtype=float)

    def status(self, codes: NDArray[np.int64]) -> bytes:
        """Its answer to a status read.

        Args:
            codes: ADC codes of its joints.
        """
        self._load_codes(codes)
        n = int(self._lib.slave_status(self._state, self._codes, self._answer))
        return bytes(self._answer[:n])

    def angle(self, code: int) -> float:
        """The core's joint angle of one ADC code in [rad].

        Args:
            code: ADC code, 0-65535.
        """
        return float(self._lib.slave_angle(self._state, code))


def _doubles(array: NDArray[np.float64]) -> ctypes._Pointer[ctypes.c_double]:
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
