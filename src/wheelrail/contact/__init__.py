"""The contact between wheel and rail: the contact models and the rules of the contact window."""

__all__: list[str] = []
