"""The ``hqcnbv`` command line."""
