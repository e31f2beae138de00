"""Robot models (data only), installed as the package ``dcm_drake.models``: the file makes this a
regular package, so that importlib.resources finds it in editable installs and on Python 3.10 too."""
