"""sdem from Python: robot dynamics generated for one robot, evaluated on NumPy arrays.

Arrays: every argument is a float64 array of shape ``(L,)`` (one state) or
``(N, L)`` (N states), C- or Fortran-ordered; other sequences are converted with
``numpy.asarray(x, dtype=float64)``, ndarrays of another dtype are refused. A
result of per-state shape ``S`` comes back as ``S`` or ``(N, *S)``: ``(n,)`` /
``(N, n)`` for vectors, ``(n, n)`` / ``(N, n, n)`` for the mass matrix, ``(4, 4)``
for poses, ``(6, n)`` for Jacobians. Names and layouts are those of
docs/generated-api.md. Wrong shapes or dtypes raise ``ValueError`` naming the
argument. Batches are evaluated with the GIL released.

``out=``: every function also takes the array to write its result into (a tuple
of arrays, in result order, for several results), as NumPy's functions do: a
C-contiguous float64 array of the result's shape that shares no memory with an
input. The call returns it. A loop that evaluates the same shapes again and again
(a controller's) then allocates nothing.
"""

from os import PathLike
from pathlib import Path
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]

class DescriptionError(ValueError):
    """A description that cannot be computed; the message is the rendered diagnostic
    (file, line, field)."""

class GenerationError(RuntimeError):
    """Deriving, optimising, evaluating or writing the generated functions failed."""

class DescriptionWarning(UserWarning):
    """A description that looks wrong but computes; the message is the rendered diagnostic."""

def load(
    path: Union[str, PathLike[str]],
    *,
    strict: bool = False,
    snap_angles: Optional[float] = None,
    friction: bool = False,
) -> Robot:
    """Loads a robot.toml or URDF file.

    Warnings are issued as ``DescriptionWarning``; ``strict=True`` raises them as a
    ``DescriptionError`` instead. ``friction=True`` keeps the joint friction of the
    description (URDF ``<dynamics>``, robot.toml ``friction``) in every dynamics
    function; by default the dynamics are rigid-body, as Pinocchio's.
    ``snap_angles=TOL`` rounds every rotation angle of the file within ``TOL``
    radians of a multiple of π/2 to that multiple (each change is reported as a
    ``DescriptionWarning`` note); by default every angle is kept as written.
    """

class Robot:
    """A validated robot description."""

    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Path: ...
    @property
    def dof(self) -> int:
        """Degrees of freedom (independent coordinates)."""
    @property
    def joint_names(self) -> list[str]:
        """The coordinates' joint names, in the order of every array's entries."""
    @property
    def frames(self) -> list[str]:
        """The named frames; each has ``fk_NAME`` and ``jacobian_NAME``."""
    def compile(
        self,
        functions: Optional[Sequence[str]] = None,
        method: str = "auto",
        precision: str = "f64",
        engine: str = "auto",
        level: int = 2,
        threads: Optional[int] = None,
    ) -> Model:
        """Generates the functions and prepares them for evaluation in process.

        ``functions``: generated names (``inverse_dynamics``, ``fk_tool``, ``fk`` for
        every frame, ``inverse_dynamics_derivatives``, ``jacobian_dot``, …); default
        the set ``sdem build`` generates. ``method``: ``le``, ``ne``, ``aba`` or
        ``auto``. ``precision``: ``f64`` (the engines evaluate in f64 only).
        ``engine``: ``auto`` (the JIT, or the interpreter where this machine has no
        native code generator), ``jit`` (native code compiled in process, the
        arithmetic of the generated C) or ``interp`` (the IR interpreter).
        ``level``: optimisation level 0, 1 or 2. ``threads``: the most threads a
        JIT batch is spread over (``None``: the machine's, for batches large
        enough to pay for them).
        """
    def build(self, out_dir: Union[str, PathLike[str]], target: str = "c", **options: Any) -> list[Path]:
        """Writes what ``sdem build`` writes (``target``: ``c``, ``rust``, ``wgsl``);
        returns the paths written. Options: ``functions``, ``level``, ``method``,
        ``params`` (``constant``, ``runtime``, ``runtime-base``), ``precision``,
        ``max_terms``, ``name``, ``trig`` (``inline``, ``libm``), ``no_std``,
        ``workgroup_size``, ``emit_ir``."""
    def verify(
        self,
        states: int = 200,
        seed: int = 1,
        functions: Optional[Sequence[str]] = None,
        method: str = "auto",
        tol: float = 1e-9,
        engine: str = "auto",
    ) -> Verification:
        """Every function, as the engine evaluates it, against sdem's numeric
        reference at random states (``sdem verify``)."""

class Verification:
    """The worst error of each function; ``str()`` gives ``sdem verify``'s table."""

    @property
    def ok(self) -> bool: ...
    @property
    def tol(self) -> float: ...
    @property
    def rows(self) -> list[dict[str, Any]]:
        """``function``, ``max_abs``, ``max_rel``, ``worst_state``, ``ok`` per function."""

class Function:
    """One generated function; call it with one array per input."""

    @property
    def name(self) -> str: ...
    @property
    def summary(self) -> str: ...
    @property
    def inputs(self) -> list[tuple[str, int]]: ...
    @property
    def outputs(self) -> list[tuple[str, list[int]]]: ...
    def __call__(self, *arrays: ArrayLike, out: Any = None) -> Any: ...

class Model:
    """A robot's compiled functions. Functions named after a frame are attributes:
    ``model.fk_tool(q)`` (4×4 pose), ``model.jacobian_tool(q)`` (6×n, world-aligned),
    ``model.jacobian_dot_tool(q, qd)``; ``model.function(name)`` reaches any name."""

    @property
    def functions(self) -> list[str]: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def dof(self) -> int: ...
    @property
    def engine(self) -> str:
        """``jit`` (native code compiled in process) or ``interp`` (the IR interpreter)."""
    def inverse_dynamics(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """τ = M(q) q̈ + c(q, q̇) + g(q): ``(n,)`` or ``(N, n)``."""
    def mass_matrix(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """M(q): ``(n, n)`` or ``(N, n, n)``."""
    def coriolis(self, q: ArrayLike, qd: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """c(q, q̇), the Coriolis and centrifugal terms."""
    def gravity(self, q: ArrayLike, *, out: Optional[Array] = None) -> Array:
        """g(q)."""
    def forward_dynamics(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """q̈ = M(q)⁻¹ (τ − c − g)."""
    def regressor(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *, out: Optional[Array] = None
    ) -> Array:
        """Y with τ = Y π: ``(n, P)`` or ``(N, n, P)`` (π as in docs/generated-api.md)."""
    def potential_energy(self, q: ArrayLike, *, out: Optional[Array] = None) -> Union[float, Array]:
        """V(q): a float, or ``(N,)``."""
    def inverse_dynamics_derivatives(
        self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, *,
        out: Optional[tuple[Array, Array, Array]] = None,
    ) -> tuple[Array, Array, Array]:
        """(τ, ∂τ/∂q, ∂τ/∂q̇); element ``[i, k]`` of a derivative is ∂τ_i/∂x_k."""
    def forward_dynamics_derivatives(
        self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, *,
        out: Optional[tuple[Array, Array, Array, Array]] = None,
    ) -> tuple[Array, Array, Array, Array]:
        """(q̈, ∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ)."""
    def function(self, name: str) -> Function: ...
    def __getattr__(self, name: str) -> Function: ...
