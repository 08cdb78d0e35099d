"""Truck and operator vibration: the thesis's body-beam model and a multibody CAT 793D."""
