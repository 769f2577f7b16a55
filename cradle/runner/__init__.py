"""Runner: computes what the config layer planned: study jobs, one-job studies, grid-error estimates."""
