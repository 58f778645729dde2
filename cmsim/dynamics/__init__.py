"""The 19-dof dynamic model: assembly of M, C, K, the packed arrays of the compiled kernel, the static
equilibrium and the time integration (:func:`cmsim.dynamics.simulate.simulate`)."""
