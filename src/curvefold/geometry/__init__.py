"""curvefold.geometry"""
