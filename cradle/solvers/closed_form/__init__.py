"""The closed form: every event of a collision a root of a monotone function in the gap (:mod:`.solver`), compiled lanes and the compiled series driver (:mod:`.kernel`)."""
