"""Time integration of eqs 2-3 with terminal events: scipy's solve_ivp (:mod:`.solver`) or the compiled Dormand-Prince 5(4) (:mod:`.compiled`)."""
