"""What the simulated user says about an environment: objects and states in its words.

:func:`environment_corrections` gives the sentences that turn an interpreted Environment
into the true one (``marker 3 is the red cube``, ``there is also a blue case with marker
1``, ``there is no marker 5``, ``the red cube (marker 3) is in the red case (marker 2)``),
which :mod:`leracs.session.corrections` reads; :func:`environments_agree` says whether
two environments describe the same table.
"""

from __future__ import annotations

from leracs.scene.entities import Entity, State, StateKind
from leracs.scene.environment import Environment

#: The table, where an object added by its marker starts.
TABLE = Entity(name="table")


def object_words(entity: Entity) -> str:
    """``red cube`` for ``<red_cube(marker_id:"3")>``."""
    return entity.name.replace("_", " ")


def mention(entity: Entity) -> str:
    """How the user names an object: ``the red cube (marker 3)``, ``the table``."""
    if entity.marker_id is None:
        return f"the {object_words(entity)}"
    return f"the {object_words(entity)} (marker {entity.marker_id})"


def state_sentence(entity: Entity, state: State) -> str:
    """A sentence that puts *entity* in *state*: ``the red cube (marker 3) is on the table``."""
    subject = mention(entity)
    if state.kind is StateKind.INSIDE_SOMETHING and state.target is not None:
        return f"{subject} is in {mention(state.target)}"
    if state.kind is StateKind.ON_SOMETHING and state.target is not None:
        return f"{subject} is on {mention(state.target)}"
    if state.kind is StateKind.INSIDE_HAND:
        return f"{subject} is in the hand"
    return f"{subject} is {state.kind.value}"


def _same_state(a: State | None, b: State | None) -> bool:
    if a is None or b is None:
        return a is b
    if a.kind is b.kind and a.target == b.target:
        return True
    # The thesis writes on_something(<case>) for a block in a case: the same place.
    targets = a.target is not None and a.target == b.target and a.target.kind.endswith("case")
    kinds = {a.kind, b.kind} == {StateKind.ON_SOMETHING, StateKind.INSIDE_SOMETHING}
    return targets and kinds


def environment_corrections(interpreted: Environment, truth: Environment) -> list[str]:
    """The sentences that turn *interpreted* into *truth* (empty when they agree).

    Objects are fixed first (renamed by their marker, added, removed), then states, in
    the truth's words, so each sentence names objects the way the previous ones left them.
    """
    sentences: list[str] = []
    seen_by_marker = {o.marker_id: o for o in interpreted.objects if o.marker_id is not None}
    true_markers = {o.marker_id for o in truth.objects if o.marker_id is not None}
    unmarked_seen = {o for o in interpreted.objects if o.marker_id is None}
    for obj in truth.objects:
        if obj.marker_id is None:
            continue
        seen = seen_by_marker.get(obj.marker_id)
        if seen is None:
            sentences.append(f"there is also a {object_words(obj)} with marker {obj.marker_id}")
        elif seen.name != obj.name:
            sentences.append(f"marker {obj.marker_id} is the {object_words(obj)}")
    for marker_id in sorted(seen_by_marker):
        if marker_id not in true_markers:
            sentences.append(f"there is no marker {marker_id}")
    for seen in sorted(unmarked_seen - set(truth.objects)):
        sentences.append(f"there is no {object_words(seen)}")
    for obj in truth.objects:
        wanted = truth.object_states.get(str(obj))
        if wanted is None:
            continue
        if obj not in interpreted.objects:
            # An object added by marker starts on the table; say where else it is.
            if not (wanted.kind is StateKind.ON_SOMETHING and wanted.target == TABLE):
                sentences.append(state_sentence(obj, wanted))
        elif not _same_state(interpreted.object_states.get(str(obj)), wanted):
            sentences.append(state_sentence(obj, wanted))
    return sentences


def expressible(interpreted: Environment, truth: Environment) -> bool:
    """Whether the sentences can describe every fix (unmarked objects cannot be added)."""
    return all(o.marker_id is not None or o in interpreted.objects for o in truth.objects)


def environments_agree(interpreted: Environment, truth: Environment) -> bool:
    """Same objects (name and marker) in the same states; a block on or in a case is the same."""
    if set(interpreted.objects) != set(truth.objects):
        return False
    return all(
        _same_state(interpreted.object_states.get(str(o)), truth.object_states.get(str(o))) for o in truth.objects
    )
