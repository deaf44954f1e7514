"""BodyGuards: escorting an operator by multiple robots under limited communication."""

__version__ = "0.1.0"
