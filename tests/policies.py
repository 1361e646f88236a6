"""The random policy of the learning tests: a scenario's learner swapped for the ``random-policy``
component type (the learner's bootstrap alone, same parameters, name and seed)."""


def random_policy(text: str) -> str:
    """Scenario YAML text with its one ``schema-learner`` component made a ``random-policy``."""
    assert text.count("type: schema-learner") == 1, "expected one schema-learner component"
    return text.replace("type: schema-learner", "type: random-policy")


def with_defaults(text: str, key: str) -> str:
    """Scenario YAML text with its learner block's own ``key`` line (and the comment lines just above
    it) taken out: the defaults' value of that group (``"generalization"``: beacon.yaml's first
    generalization over the defaults' 3000 baby schemata, not its 6000, so that it comes within a
    test's budget)."""
    lines = text.splitlines(keepends=True)
    (at,) = [i for i, line in enumerate(lines) if line.startswith(f"      {key}:")]
    first = at
    while first > 0 and lines[first - 1].startswith("      #"):
        first -= 1
    return "".join(lines[:first] + lines[at + 1 :])


def with_learner(text: str, *lines: str) -> str:
    """Scenario YAML text with ``lines`` (``"generalization: {min_schemata: 600}"``) added to the
    parameters of its one ``schema-learner`` (or ``random-policy``) component; a key the block
    already has fails."""
    heads = [f"type: {t}\n    parameters:\n" for t in ("schema-learner", "random-policy")]
    (head,) = [h for h in heads if text.count(h) == 1] or [None]
    assert head is not None, "expected one learner component with a parameters block"
    block = text.split(head)[1].split("\n  ")[0]
    for line in lines:
        assert f"\n      {line.split(':')[0]}:" not in "\n" + block, f"the block has {line.split(':')[0]} already"
    return text.replace(head, head + "".join(f"      {line}\n" for line in lines), 1)
