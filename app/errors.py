"""Exceptions of the app package."""


class ScenarioError(ValueError):
    """A scenario file or override with an unknown, missing or malformed key.

    ``source`` is the file (or "--set"), ``key`` the dotted key.
    """

    def __init__(self, source: str, key: str, message: str):
        self.source = source
        self.key = key
        super().__init__(f"{source}: key {key!r}: {message}")


class UnknownScenario(ValueError):
    def __init__(self, name: str, known: list[str]):
        self.name = name
        self.known = known
        super().__init__(f"unknown scenario {name!r}: give a YAML path or one of: {', '.join(known)}")
