"""The built-in model: its compiled kernels and the numba-free modules around them.

Kernel modules (``vec``, ``airfoil_lookup``, ``inflow``, ``rotor``, ``fuselage``, ``surface``,
``rigid_body``, ``aircraft``) are decorated with :func:`rotortrim._jit.njit`, numba's own decorator: importing
one imports numba. ``layout`` (the packed-array columns), ``pack`` (an aircraft into those arrays),
``atmosphere`` and ``momentum`` have no kernels and import no numba; they are what other layers read
(:mod:`rotortrim._jit`, rule 4). Importing this package imports none of them."""
