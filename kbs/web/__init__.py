"""The web page and HTTP API of ``cogmap serve`` (:mod:`kbs.web.app`); the page's HTML, JS
and CSS are in ``static/`` (no build step, no CDN). Imports FastAPI: only ``serve`` loads it."""
