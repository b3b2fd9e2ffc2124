"""FZ6xx: the connections of chained systems (``fuzzydsl.chain``): ranges handed from one
system to the next, chain inputs, outputs nobody reads. Declared here for the documentation,
``--explain`` and SARIF; ``fuzzydsl.chain.lint`` runs them on a chain (they take a ``Chain``,
not a ``System``, so the system linter never calls them)."""
