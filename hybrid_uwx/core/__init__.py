"""What every run shares: the solver and callback protocols (``protocol``), the one time
loop (``loop``) and the duties it runs around the steps (``callbacks``)."""
