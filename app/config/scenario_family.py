"""Many scenarios of one base that differ in a few keys (a sweep's cells), each built once and fast.

``ScenarioFamily(raw, source, fixed)`` applies the fixed overrides and validates the base once
(a base that is not valid alone is left to each member to build whole);
``member(pairs)`` is the base with (key, value) overrides, where only the sections the keys name
are built again (strictly, as the loader builds them) and the rest are the base's, already
validated; ``Scenario.__post_init__`` checks the whole again. A key outside a section (``duration``,
``robot``, ``seed``) builds the whole scenario. The result equals ``scenario_from_dict`` with the
same overrides (tests/test_sweep.py).
"""

from __future__ import annotations

import dataclasses

from app.errors import ScenarioError

from .scenario import Scenario, as_scenario_error, scenario_from_dict, with_overrides
from .strict_yaml import Invalid, apply_overrides, build, schema

#: the Scenario fields that are plain sections (robot_variant is split out of robot: the whole is rebuilt)
SECTIONS = tuple(name for name, tp in schema(Scenario)[0].items()
                 if dataclasses.is_dataclass(tp) and name != "robot_variant")


class ScenarioFamily:
    def __init__(self, raw: dict, source: str, fixed: list | tuple = ()):
        self.source = source
        self.data = with_overrides(raw, list(fixed))
        try:
            self.base: Scenario | None = scenario_from_dict(self.data, source)
        except ScenarioError:  # a base the members' keys may repair (set: {delay.seconds: 2}, grid: {duration: ...})
            self.base = None
        self._types = schema(Scenario)[0]

    def member(self, pairs: list[tuple[str, object]]) -> Scenario:
        """The base with ``pairs`` applied; a ``ScenarioError`` naming ``--set`` and the key for a refused value."""
        touched = {key.split(".", 1)[0] for key, _ in pairs}
        if self.base is None or not touched <= set(SECTIONS):
            return scenario_from_dict(self.data, self.source, pairs)
        data = apply_overrides({name: self.data.get(name, {}) for name in touched}, pairs)
        try:
            sections = {name: build(self._types[name], data[name], name) for name in touched}
            return dataclasses.replace(self.base, **sections)
        except Invalid as exc:
            raise as_scenario_error(exc, self.source, pairs) from None
