"""Fitting networks to measurements: ``springnet fit FILE`` and ``springnet.fit(...)`` (docs/fitting.md).

* :mod:`.spec` — the fit file (model, free parameters with bounds, data files with their experiments),
* :mod:`.data` — measured CSV files (units in the header, sigma columns),
* :mod:`.linear` — a linear network with its parameters as data: exact responses and sensitivities,
* :mod:`.residuals` — the model on each data file's grid and the weighted residuals,
* :mod:`.solve` — bounded least squares from several starts, standard errors, identifiability, AIC/BIC,
* :mod:`.report`, :mod:`.plot` — fit.json, fitted_model.yaml, the terminal summary, the figures,
* :mod:`.api` — ``fit``, ``run_fit``, ``compare``; :mod:`.cli` — the ``fit`` subcommand.

``springnet.fit`` is the function (``springnet/__init__.py`` binds it lazily); the modules of this
package are ``springnet.fitting.*``, e.g. ``from springnet.fitting.spec import load_fit_file``.
"""
