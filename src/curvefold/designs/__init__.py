"""curvefold.designs"""
