"""curvefold.studies"""
