"""The BodyGuards strategy: plain Python over numpy arrays; time is always an argument."""
