from curvefold.cli import app

app()
