"""Object catalogues: which kinds of object a deployment has, in which colours and sizes.

A catalogue is a JSON (or YAML, when PyYAML is installed) file::

    {"name": "tabletop",
     "palette": {"red": [0.85, 0.1, 0.1], "blue": [0.1, 0.25, 0.85]},
     "kinds": [{"kind": "cube", "colours": ["red", "blue"], "size_m": [0.045, 0.045, 0.045],
                "tolerance": 0.4, "marker_ids": [3, 4]}],
     "fixtures": false}

``palette`` gives each colour name as sRGB 0..1 (see :class:`leracs.perception.colour.Palette`:
a colour is the palette entry nearest in hue, so leave ``orange`` out and an orange-red
object is red); ``size_m`` is the nominal outer size (x, y, z), ``tolerance`` the relative
slack (0.4: ±40%); ``marker_ids``, if given, are the only markers that kind carries;
``fixtures`` says whether to look for the fuse rail and bus bars. The packaged catalogues
are ``thesis`` (every object of the thesis, the default), ``tabletop`` and ``fuse_rack``.
"""

from __future__ import annotations

import json
import math
from functools import cache
from importlib import resources
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from leracs.perception.colour import Palette
from leracs.perception.errors import PerceptionError
from leracs.scene.layout import ObjectKind

#: Kinds a marker can be on (the fixtures carry none; the calibration board is an asset).
MARKABLE_KINDS = (
    ObjectKind.CUBE,
    ObjectKind.RECTANGLE,
    ObjectKind.CASE,
    ObjectKind.FUSE_HOLDER,
    ObjectKind.DUMMY_FUSE,
)
DEFAULT_CATALOGUE = "thesis"


class CatalogueKind(BaseModel):
    """One kind of marked object in a deployment."""

    model_config = ConfigDict(frozen=True)

    kind: ObjectKind
    colours: tuple[str, ...] = Field(min_length=1)
    size_m: tuple[float, float, float] = Field(description="nominal outer size x, y, z (m)")
    tolerance: float = Field(0.4, ge=0.0, lt=1.0, description="relative slack on the size")
    marker_ids: tuple[int, ...] | None = None

    @property
    def aspect(self) -> float:
        """Height over the smaller footprint side (1 for a cube, 2 for a standing rectangle)."""
        return self.size_m[2] / min(self.size_m[0], self.size_m[1])

    def fits_width(self, width_m: float) -> bool:
        """Whether a measured footprint side *width_m* is within tolerance of the nominal."""
        nominal = min(self.size_m[0], self.size_m[1])
        return abs(math.log(max(width_m, 1e-6) / nominal)) <= math.log(1.0 + self.tolerance) + 0.05


class Catalogue(BaseModel):
    """The objects perception may report, with the palette of their colours."""

    model_config = ConfigDict(frozen=True)

    name: str
    description: str = ""
    palette: dict[str, tuple[float, float, float]]
    kinds: tuple[CatalogueKind, ...] = Field(min_length=1)
    fixtures: bool = False

    @model_validator(mode="after")
    def _check(self) -> Catalogue:
        for entry in self.kinds:
            if entry.kind not in MARKABLE_KINDS:
                allowed = ", ".join(k.value for k in MARKABLE_KINDS)
                raise ValueError(f"kind {entry.kind.value} carries no marker; catalogue kinds: {allowed}")
            unknown = [c for c in entry.colours if c not in self.palette]
            if unknown:
                raise ValueError(
                    f"{entry.kind.value} comes in {', '.join(unknown)}, which the palette lacks "
                    f"(palette: {', '.join(self.palette)})"
                )
        return self

    def entry(self, kind: ObjectKind) -> CatalogueKind | None:
        return next((e for e in self.kinds if e.kind is kind), None)

    @property
    def object_palette(self) -> Palette:
        """The palette of every colour some kind comes in."""
        return _palette(tuple((n, self.palette[n]) for n in self.palette if any(n in e.colours for e in self.kinds)))

    def candidates(self, colour: str | None, marker_id: int | None = None) -> list[CatalogueKind]:
        """Kinds that come in *colour* (any when None) and may carry *marker_id*; all the
        marker's kinds when no kind comes in that colour."""
        by_marker = [e for e in self.kinds if marker_id is None or e.marker_ids is None or marker_id in e.marker_ids]
        by_marker = by_marker or list(self.kinds)
        coloured = [e for e in by_marker if colour is None or colour in e.colours]
        return coloured or by_marker


@cache
def _palette(colours: tuple[tuple[str, tuple[float, float, float]], ...]) -> Palette:
    return Palette(dict(colours))


def catalogue_names() -> list[str]:
    """The catalogues shipped with LERACS."""
    folder = resources.files("leracs.perception") / "catalogues"
    return sorted(p.name.removesuffix(".json") for p in folder.iterdir() if p.name.endswith(".json"))


@cache
def packaged_catalogue(name: str = DEFAULT_CATALOGUE) -> Catalogue:
    """A catalogue shipped with LERACS (``thesis``, ``tabletop``, ``fuse_rack``)."""
    if name not in catalogue_names():
        raise PerceptionError(f"unknown object catalogue {name!r}; packaged: {', '.join(catalogue_names())}")
    text = (resources.files("leracs.perception") / "catalogues" / f"{name}.json").read_text()
    return Catalogue.model_validate_json(text)


def load_catalogue(source: str | Path) -> Catalogue:
    """A catalogue from a file (``.json``, ``.yaml``/``.yml``) or a packaged one by name."""
    path = Path(source)
    if not path.suffix and not path.exists():
        return packaged_catalogue(str(source))
    try:
        text = path.read_text()
    except OSError as exc:
        raise PerceptionError(f"cannot read object catalogue {path}: {exc.strerror or exc}") from None
    try:
        if path.suffix.lower() in (".yaml", ".yml"):
            try:
                import yaml
            except ImportError:
                raise PerceptionError(f"{path} is YAML but PyYAML is not installed; give it as JSON") from None
            data = yaml.safe_load(text)
        else:
            data = json.loads(text)
        return Catalogue.model_validate(data)
    except (ValueError, ValidationError) as exc:
        first = str(exc).splitlines()
        detail = first[-1].strip() if len(first) > 1 else (first[0] if first else "")
        raise PerceptionError(
            f"object catalogue {path} is not valid: {detail}; expected name, palette "
            "{colour: [r, g, b]}, kinds [{kind, colours, size_m, tolerance, marker_ids}]"
        ) from None
