"""Borrowed array views for the plant's compiled entry points: no reference counting below them.

numba counts the references to every array it handles: each array argument a compiled function
receives (every member of a tuple of arrays too), and each copy of an array reference a
function makes (a tuple unpacked into names, a helper inlined at numba's IR level), costs an
atomic increment on entry and an atomic decrement on exit. The plant's derivative handles about
650 such references per call, and the locked instructions, which also stall the instructions
around them, took about a quarter of the whole plant's time (docs/performance.md, "Plant
step"). An array whose ``meminfo`` (the owner's record) is null is not counted: numba's
increment and decrement skip a null one.

:func:`borrowed` returns the same arrays (same data, shape, strides) with a null ``meminfo``, as
``numba.carray`` makes them. It is for the top of a compiled entry point whose caller holds the
arrays for the whole call (the Python caller, or the entry point's own local arrays kept alive
to its end with :func:`keep`): a borrowed view must not outlive the call, be returned, or be
stored in a container that does.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

from llvmlite import ir
from numba import njit
from numba.core import types
from numba.extending import intrinsic

_T = TypeVar("_T")


def _strip(context: Any, builder: Any, ty: Any, val: Any) -> Any:
    """The LLVM value ``val`` of numba type ``ty`` with every array's meminfo and parent null."""
    if isinstance(ty, types.Array):
        ary = context.make_array(ty)(context, builder, value=val)
        ary.meminfo = ir.Constant(ary.meminfo.type, None)
        ary.parent = ir.Constant(ary.parent.type, None)
        return ary._getvalue()
    if isinstance(ty, types.BaseTuple):
        out = ir.Constant(val.type, ir.Undefined)
        members: tuple[Any, ...] = cast(Any, ty).types
        for i, t in enumerate(members):
            item = _strip(context, builder, t, builder.extract_value(val, i))
            out = builder.insert_value(out, item, i)
        return out
    return val


def _borrowed(typingctx: Any, val: Any) -> Any:
    def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
        return _strip(context, builder, sig.args[0], args[0])

    return val(val), codegen


# ``borrowed(a)``: ``a`` (an array, or a tuple of arrays, nested tuples and scalars) as views
# that numba does not reference-count (module docstring); compiled code only
borrowed = cast(Callable[[_T], _T], intrinsic(_borrowed))


@njit(cache=True)
def keep(a: Any) -> int:
    """A use of ``a`` (its first dimension): called at the end of a function, it keeps a local
    array that was lent out by :func:`borrowed` alive until then (numba frees a local array
    after its last use)."""
    return int(a.shape[0])
