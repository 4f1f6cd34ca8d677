"""The HTTP service: a thin FastAPI layer over ``ssp_core``."""
