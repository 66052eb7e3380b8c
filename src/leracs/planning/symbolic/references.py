"""Noun phrases and what they refer to: "the red block", "one of the cases", "marker 3".

A :class:`NounPhrase` is what the parser read; :func:`resolve` finds the objects of the
Environment it names, for a role (something to move, a container, a fuse holder). A marker
id the user gave wins when it fits the description; when it does not (or does not exist)
and the description alone names one object, the description wins and a note says so;
otherwise the reference is ambiguous and the result carries a question.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from enum import StrEnum

from leracs.planning.symbolic import geometry, lexicon, spatial
from leracs.planning.symbolic.spatial import Qualifier
from leracs.robot.markers import MarkerMap
from leracs.robot.symbolic import capacity, is_graspable
from leracs.scene.entities import Entity
from leracs.scene.environment import Environment


class Role(StrEnum):
    """What a reference must be to fill its slot."""

    ITEM = "item"  # something the gripper can move
    CONTAINER = "container"
    HOLDER = "holder"
    ANY = "any"


class Mode(StrEnum):
    """How many of the candidates are meant."""

    ONE = "one"  # the one object the phrase names ("the red cube")
    ANY = "any"  # any one of them ("one of the blocks")
    ALL = "all"  # every one of them ("the blocks", "both cases")


#: Numbers before a plural noun that say how many objects are meant ("two fuses").
_HOW_MANY: dict[str, int] = lexicon.number_map("references.HOW_MANY")

@dataclass
class NounPhrase:
    """A reference as written: quantifier, colours, kind, marker id, pronoun, adjectives."""

    text: str = ""
    quantifier: Mode | None = None
    other: bool = False
    colours: list[str] = field(default_factory=list)
    kind: str | None = None
    plural: bool = False
    marker: str | None = None
    pronoun: str | None = None
    adjectives: set[str] = field(default_factory=set)
    bare: bool = False  # no article or quantifier ("cube to me"): as loose as "a cube"
    places: list[Qualifier] = field(default_factory=list)  # "on the left", "the biggest", "next to X"
    unknown: list[str] = field(default_factory=list)  # modifiers not in the lexicon ("the crimson cube")
    not_colours: list[str] = field(default_factory=list)  # "the cube that isn't red"
    excluded: list[NounPhrase] = field(default_factory=list)  # "all the cubes except the red one"

    @property
    def described(self) -> bool:
        """True when the phrase says more than a marker id (colour or a specific kind)."""
        return bool(self.colours) or self.kind not in (None, "thing")


@dataclass
class Reference:
    """The objects a noun phrase names, or why it names none."""

    ids: list[str]
    mode: Mode
    notes: list[str] = field(default_factory=list)
    question: str | None = None

    @property
    def ok(self) -> bool:
        return self.question is None and bool(self.ids)


def describe(entity: Entity, environment: Environment | None = None) -> str:
    """Words for an entity: "the red cube", or "the fuse holder (marker 0)" when names repeat."""
    words = entity.name.replace("_", " ")
    if environment is not None and entity.marker_id is not None:
        same = [o for o in environment.objects if o.name == entity.name]
        if len(same) > 1:
            return f"the {words} (marker {entity.marker_id})"
    return f"the {words}"


def describe_id(marker_id: str, environment: Environment) -> str:
    entity = environment.by_marker(marker_id)
    return describe(entity, environment) if entity is not None else f"marker {marker_id}"


def list_objects(ids: list[str], environment: Environment, conjunction: str = "or") -> str:
    words = []
    for m in ids:
        text = describe_id(m, environment)
        words.append(text if "(marker" in text else f"{text} (marker {m})")
    if len(words) <= 1:
        return "".join(words)
    return ", ".join(words[:-1]) + f" {conjunction} " + words[-1]


def fits_role(entity: Entity, role: Role) -> bool:
    """Whether *entity* can fill a slot of *role* (the gripper can move it, it holds things)."""
    if entity.marker_id is None:
        return False
    if role is Role.ITEM:
        return is_graspable(entity)
    if role is Role.CONTAINER:
        return capacity(entity) is not None
    if role is Role.HOLDER:
        return entity.kind == "fuse_holder"
    return True


def kind_matches(entity: Entity, kind: str | None) -> bool:
    """Whether *entity* is of the kind a noun names ("thing" and no kind fit anything)."""
    if kind in (None, "thing"):
        return True
    if kind == "dummy_fuse":
        return entity.kind in ("dummy_fuse", "fuse")
    return entity.kind == kind


def _described(np: NounPhrase, pool: list[Entity]) -> list[Entity]:
    out = [e for e in pool if kind_matches(e, np.kind)]
    if np.colours:
        out = [e for e in out if e.colour in np.colours]
    if np.not_colours:
        out = [e for e in out if e.colour not in np.not_colours]
    return out


def _without_excluded(
    np: NounPhrase, described: list[Entity], environment: Environment, markers: MarkerMap | None
) -> list[Entity] | Reference:
    """*described* less the objects *np*'s "except ..." phrases name (a question when one
    of them names nothing or is itself unclear)."""
    out = described
    for other in np.excluded:
        if other.kind in (None, "thing") and np.kind not in (None, "thing"):
            other = replace(other, kind=np.kind)  # "the cubes except the red one": the red cube
        ref = resolve(other, Role.ANY, environment, markers)
        if not ref.ok:
            return Reference([], Mode.ONE, question=ref.question)
        out = [e for e in out if e.marker_id not in ref.ids]
    return out


def _role_word(role: Role) -> str:
    return {Role.ITEM: "object to move", Role.CONTAINER: "container", Role.HOLDER: "fuse holder"}.get(
        role, "object"
    )


def _phrase(np: NounPhrase) -> str:
    return np.text.strip() or "that"


def resolve(
    np: NounPhrase,
    role: Role,
    environment: Environment,
    markers: MarkerMap | None = None,
    exclude: tuple[str, ...] = (),
    loose: bool = False,
) -> Reference:
    """The objects of *environment* that *np* names in *role*; *exclude* drops ids ("other");
    with *loose* (the instruction says any one will do) "the block" may be any of the blocks."""
    pool = [o for o in environment.objects if fits_role(o, role)]
    if role is Role.ITEM and np.kind == "case" and "box" in np.text.replace("boxes", "box").split():
        # "box" is a block when it is the thing moved ("put the red box in the blue case")
        np = NounPhrase(**{**np.__dict__, "kind": "cube", "adjectives": set(np.adjectives)})
    mode = np.quantifier or (Mode.ALL if np.plural else Mode.ONE)
    described = _described(np, pool)
    # "block" means cube; when no cube has that colour, a rectangle of that colour will do.
    if not described and np.kind == "cube" and np.colours:
        as_rectangle = NounPhrase(colours=np.colours, kind="rectangle")
        described = _described(as_rectangle, pool)
    if np.kind == "cube" and "cube" not in np.text and any(q.measure in spatial.SIZES for q in np.places):
        # "the biggest block": a block may be a rectangle when sizes are compared
        described = [e for e in pool if e.kind in ("cube", "rectangle") and (not np.colours or e.colour in np.colours)]
    if np.other:
        described = [e for e in described if e.marker_id not in exclude] or described
    if np.excluded:
        kept = _without_excluded(np, described, environment, markers)
        if isinstance(kept, Reference):
            return kept
        described = kept
    notes: list[str] = []
    if np.marker is not None:
        named = environment.by_marker(np.marker)
        if named is not None and named in described and (np.described or fits_role(named, role)):
            return Reference([np.marker], Mode.ONE)
        if not np.described:
            if named is None:
                return Reference([], mode, question=_no_marker(np.marker, environment))
            return Reference(
                [], mode,
                question=f"{describe(named, environment)} (marker {np.marker}) is not a {_role_word(role)}; "
                "which object do you mean?",
            )
        if len(described) == 1:
            chosen = described[0]
            assert chosen.marker_id is not None
            said = (
                f"there is no marker {np.marker}"
                if named is None
                else f"marker {np.marker} is {describe(named, environment)}"
            )
            notes.append(
                f"{said}, so for \"{_phrase(np)}\" I used {describe(chosen, environment)} (marker {chosen.marker_id})"
            )
            return Reference([chosen.marker_id], Mode.ONE, notes)
        if not described:
            return Reference([], mode, question=_nothing(np, role, pool, environment))
        ids = [e.marker_id for e in described if e.marker_id is not None]
        return Reference(
            [], mode,
            question=(
                f"marker {np.marker} does not fit \"{_phrase(np)}\"; "
                f"do you mean {list_objects(ids, environment)}?"
            ),
        )
    if not described:
        return Reference([], mode, question=_nothing(np, role, pool, environment))
    ids = [e.marker_id for e in described if e.marker_id is not None]
    if "middle" in np.adjectives:
        middle = geometry.middle_of(ids, markers) if markers is not None else None
        if middle is None:
            return Reference(
                [], mode,
                question=f"which one is \"{_phrase(np)}\"? I see {list_objects(ids, environment)}",
            )
        return Reference([middle], Mode.ONE)
    if "outer" in np.adjectives and markers is not None and len(ids) > 1:
        middle = geometry.middle_of(ids, markers)
        ids = [m for m in ids if m != middle]  # "the outer holder": not the one in the middle
    if np.unknown and len(ids) > 1:
        said = ", ".join(f'"{w}"' for w in np.unknown)
        return Reference(
            [], mode,
            question=f'I do not know the word {said} in "{_phrase(np)}"; do you mean {list_objects(ids, environment)}?',
        )
    if np.places and mode is Mode.ONE and len(ids) > 1:
        return _by_place(np, ids, environment, markers)
    for q in np.places:  # "the blue case next to marker 9": the anchor must exist even when one case fits
        if q.anchor is not None and q.anchor_ids is None and q.anchor.pronoun is None:
            anchor = resolve(q.anchor, Role.ANY, environment, markers)
            if not anchor.ok:
                return Reference([], mode, question=anchor.question)
    if np.other and mode is Mode.ONE and len(ids) > 1:
        mode = Mode.ANY  # "the other block" after "one of the blocks": distinct from that one
    if np.text.split()[:1] == ["anything"] and len(ids) > 1:  # "anything but the cubes": one of them, or all?
        return Reference([], mode, question=f'by "{_phrase(np)}" do you mean one of {list_objects(ids, environment)}, '
                         "or all of them?")
    generic = not np.colours and np.marker is None and not np.adjectives and not np.other
    if mode is Mode.ONE and len(ids) > 1 and generic and (loose or np.bare):
        notes.append(f"any of {list_objects(ids, environment)} will do for \"{_phrase(np)}\"")
        return Reference(ids, Mode.ANY, notes)
    if mode is Mode.ONE and len(ids) > 1:
        return Reference(
            [], mode,
            question=f"which one do you mean by \"{_phrase(np)}\": {list_objects(ids, environment)}?",
        )
    counted = next((w for w in np.text.split() if w in _HOW_MANY), None)
    if counted is not None and np.plural and _HOW_MANY[counted] > len(ids):  # "put two fuses into the holders"
        return Reference(
            [], mode, question=f"I see only {list_objects(ids, environment, 'and')}, not {counted}; what should I use?"
        )
    return Reference(ids, mode, notes)


def all_blocks_question(np: NounPhrase, environment: Environment) -> str | None:
    """ "put ALL the blocks in the red box" (or "every block except the red cube") with
    rectangles on the table: the cubes only, or the rectangles too? (a question; None when
    the phrase is not "all the blocks")."""
    said_blocks = bool({"block", "blocks"} & set(np.text.split()))
    if np.quantifier is not Mode.ALL or np.kind != "cube" or not said_blocks or np.colours:
        return None
    cubes = [e.marker_id for e in environment.objects if e.kind == "cube" and e.marker_id is not None]
    rectangles = [e.marker_id for e in environment.objects if e.kind == "rectangle" and e.marker_id is not None]
    if not rectangles or any(other.kind == "rectangle" for other in np.excluded):
        return None  # "all the blocks except the rectangles": the cubes
    return (
        f'by "{_phrase(np)}" do you mean {list_objects(cubes, environment, "and")}, '
        f'or {list_objects(rectangles, environment, "and")} too?'
    )


def _by_place(np: NounPhrase, ids: list[str], environment: Environment, markers: MarkerMap | None) -> Reference:
    """The one of *ids* that *np*'s place, size or order words pick (:mod:`.spatial`),
    with a note naming it; a tie or an unknown anchor is a question."""
    phrase = _phrase(np)
    if markers is None:
        return Reference([], Mode.ONE, question=f"I cannot see where things are; by \"{phrase}\" do you mean "
                         f"{list_objects(ids, environment)}?")
    places: list[Qualifier] = []
    anchor_words = ""
    for q in np.places:
        if q.anchor is not None and q.anchor_ids is None:
            anchor = resolve(q.anchor, Role.ANY, environment, markers)
            if not anchor.ok:
                return Reference([], Mode.ONE, question=anchor.question)
            ids_of_anchor = anchor.ids
            if q.anchor2 is not None:
                other = resolve(q.anchor2, Role.ANY, environment, markers)
                if not other.ok:
                    return Reference([], Mode.ONE, question=other.question)
                ids_of_anchor = [*anchor.ids, *other.ids]
            q = replace(q, anchor_ids=ids_of_anchor)
        if q.anchor_ids:
            anchor_words = list_objects(q.anchor_ids, environment, "and")
        places.append(q)
    left = spatial.rank(places, ids, markers)
    if len(left) != 1:
        return Reference(
            [], Mode.ONE,
            question=f"which one do you mean by \"{phrase}\": {list_objects(left or ids, environment)}? "
            "From where I stand they are about the same",
        )
    chosen = left[0]
    said = ", ".join(q.said(anchor_words) for q in places)
    return Reference([chosen], Mode.ONE, [f"by \"{phrase}\" I took {list_objects([chosen], environment)}, {said}"])


def _no_marker(marker: str, environment: Environment) -> str:
    known = ", ".join(environment.marker_ids())
    return f"there is no marker {marker} on the table (markers: {known}); which object do you mean?"


def on_the_table(environment: Environment) -> str:
    """The objects with markers, in words ("the red cube, the blue cube, the red case")."""
    return ", ".join(describe(e, environment) for e in environment.objects if e.marker_id is not None)


def _nothing(np: NounPhrase, role: Role, pool: list[Entity], environment: Environment) -> str:
    fitting = ", ".join(describe(e, environment) for e in pool) or "nothing of that kind"
    table = on_the_table(environment)
    return (
        f"I see no {_phrase(np).removeprefix('the ')} here (as the {_role_word(role)}: {fitting}); "
        f"on the table are {table}. Which one do you mean?"
    )
