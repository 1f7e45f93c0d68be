"""curvefold.io"""
