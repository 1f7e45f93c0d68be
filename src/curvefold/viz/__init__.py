"""curvefold.viz"""
