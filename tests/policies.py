"""The random policy of the learning tests: a scenario's learner swapped for the ``random-policy``
component type (the learner's bootstrap alone, same parameters, name and seed)."""


def random_policy(text: str) -> str:
    """Scenario YAML text with its one ``schema-learner`` component made a ``random-policy``."""
    assert text.count("type: schema-learner") == 1, "expected one schema-learner component"
    return text.replace("type: schema-learner", "type: random-policy")
