"""The studies: each runs a set of scenes through the one executor (runs.run_all, runs.execute) and writes its
CSV, charts and report; each is an `spsph` subcommand (cli.py).

- compare: methods x resolutions x parameters, error against cost (`spsph compare`)
- stability: density contrast x interface x method (`spsph stability`)
- liquids: free surfaces and liquids against their references (`spsph liquids`)
- free_surfaces: every method from vacuum to thin atmospheres, with costs (`spsph free-surfaces`)
- validation: the long validation runs (`spsph validate`)
"""
