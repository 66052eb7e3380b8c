"""Task-sequence steps as typed calls, read without eval.

The thesis's models wrote steps such as ``move_to_marker("3")``,
``push("1", ["right", "right"])`` or ``self.move_to_marker(\\"1\\")``. :func:`read_call`
tokenises such a string into a name and literal arguments (strings, integers, lists of
strings); :meth:`PrimitiveRegistry.parse` then checks them against the primitive's
signature.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from leracs.errors import LeracsError


class CallSyntaxError(LeracsError):
    """A step that is not a call of the form name(arg, ...)."""


Arg = str | int | list[str]


@dataclass(frozen=True)
class Call:
    """One step: a primitive name and its (validated) arguments."""

    name: str
    args: tuple[str | tuple[str, ...], ...] = ()

    def __str__(self) -> str:
        def fmt(a: str | tuple[str, ...]) -> str:
            if isinstance(a, tuple):
                return "[" + ", ".join(f'"{x}"' for x in a) + "]"
            return f'"{a}"'

        return f"{self.name}({', '.join(fmt(a) for a in self.args)})"


_NAME = re.compile(r"\s*(?:self\s*\.\s*)?([A-Za-z_][A-Za-z0-9_]*)\s*\(")
_TOKEN = re.compile(
    r"""\s*(?:
        (?P<str>\\?"[^"\\]*\\?" | \\?'[^'\\]*\\?' | `[^`]*`)
      | (?P<int>-?\d+)
      | (?P<bare>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<punct>[\[\],)])
    )""",
    re.VERBOSE,
)


def _unquote(token: str) -> str:
    return token.replace('\\"', '"').replace("\\'", "'").strip("\"'`")


def read_call(text: str) -> tuple[str, list[Arg]]:
    """Split ``name(args)`` into the name and its literal arguments."""
    source = text.strip().rstrip(";").strip()
    match = _NAME.match(source)
    if not match:
        raise CallSyntaxError(f'not a step: {text!r}; expected name(arguments), e.g. pick("3")')
    name = match.group(1)
    pos = match.end()
    args: list[Arg] = []
    stack: list[list[str]] = []
    expect_value = True
    while True:
        tok = _TOKEN.match(source, pos)
        if not tok:
            raise CallSyntaxError(f"cannot read the arguments of {text!r} at {source[pos : pos + 15]!r}")
        pos = tok.end()
        value: Arg | None = None
        if tok.group("str") is not None:
            value = _unquote(tok.group("str"))
        elif tok.group("int") is not None:
            value = int(tok.group("int"))
        elif tok.group("bare") is not None:
            value = tok.group("bare")
        punct = tok.group("punct")
        if value is not None:
            if not expect_value:
                raise CallSyntaxError(f"missing ',' between arguments in {text!r}")
            if stack:
                stack[-1].append(str(value))
            else:
                args.append(value)
            expect_value = False
        elif punct == "[":
            if stack:
                raise CallSyntaxError(f"nested lists are not allowed in {text!r}")
            stack.append([])
            expect_value = True
        elif punct == "]":
            if not stack:
                raise CallSyntaxError(f"unbalanced ']' in {text!r}")
            items = stack.pop()
            args.append(items)
            expect_value = False
        elif punct == ",":
            expect_value = True
        elif punct == ")":
            if stack:
                raise CallSyntaxError(f"list not closed in {text!r}")
            break
    if source[pos:].strip():
        raise CallSyntaxError(f"unexpected text after the call: {source[pos:]!r}")
    return name, args
