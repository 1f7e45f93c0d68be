"""curvefold.mechanics"""
