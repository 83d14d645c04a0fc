"""spsph pipeline: scenes -> particles -> run file -> solver -> frames -> analysis and charts."""

__version__ = "0.1.0"
