"""The web app (FastAPI + WebSocket) and its static page."""
