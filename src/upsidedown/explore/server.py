"""The explorer's web server: a small Starlette app serving the page and a JSON API.

Routes (every state is the page's URL query, see :mod:`.state`):

- ``/``: the page; ``/static/...`` its script and style; ``/vendor/plotly.min.js`` the
  plotting library, served from the installed ``plotly`` package (nothing from the network);
- ``/api/controls``: the controls (design fields, operating point) and the start state;
- ``/api/point``, ``/api/map``, ``/api/phases``: the results for a state (:mod:`.views`; at a
  heading, the three-dimensional model's, :mod:`.heading_views`); ``/api/headings``: the
  traction margin over every heading at the state's inclination and thickness;
- ``/download/design.toml``, ``/download/map.csv``, ``/download/map.nc``: files;
- ``/api/stats``: how many requests were computed, served from the cache or dropped.

Work does not pile up: results are cached by what they depend on (a theta slider does not
recompute the map or the phases), identical requests in flight share one computation, at most
``workers`` computations run at once, and a request that waited while a newer one from the same
page (``client``, ``seq``) arrived, or whose page went away, is dropped unanswered
(``superseded``). A bad state is answered 400 with the command line's messages by key; an
unexpected error 500 with a short message; the server goes on either way.
"""

from __future__ import annotations

import asyncio
import hashlib
import logging
import tempfile
import threading
import time
from collections import Counter, OrderedDict
from collections.abc import Callable
from importlib.resources import files
from pathlib import Path
from typing import Any
from urllib.parse import urlencode

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from ..io import design_to_toml
from .controls import design_controls, lateral_controls, output_controls, point_controls
from .heading_views import heading_curve
from .state import State, StateError, read_state
from .views import design_view, map_payload, map_spec, margin_map, phases_view, point_view

__all__ = ["create_app", "Explorer", "plotly_js_path", "LOOPBACK_HOSTS"]

log = logging.getLogger("upsidedown.explore")

#: Host names a server bound to the loopback address answers to (a page of another site that
#: renames itself to 127.0.0.1 is refused).
LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "[::1]", "::1")

STATIC = files("upsidedown.explore") / "static"


def plotly_js_path() -> Path:
    """The plotly.js bundle shipped inside the ``plotly`` Python package."""
    import plotly

    path = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: the plotly package has no plotly.min.js")
    return path


def _digest(key: str) -> str:
    return hashlib.sha1(key.encode()).hexdigest()[:16]


def _query(pairs) -> str:
    return urlencode(list(pairs))


def point_key(state: State) -> str:
    return "point" + state.design_key + state.point_key + repr(state.pinned)


def compute_point(state: State) -> dict:
    """The operating point and its scene, the design table, the pinned design's point."""
    out = {
        "point": point_view(state.robot, state.options),
        "design": design_view(state.robot),
        "warnings": state.warnings,
        "design_query": _query(state.design_pairs),
    }
    if state.pinned is not None:
        pinned = point_view(state.pinned, state.options)
        pinned.pop("scene")
        out["pinned"] = pinned
    return out


def map_key(state: State) -> str:
    return "map" + state.design_key + repr(map_spec(state)) + repr(state.pinned)


def compute_map(state: State) -> dict:
    """The margin map of the state (and of the pinned design, on the same grid)."""
    spec = map_spec(state)
    out = {"key": _digest(map_key(state)), "map": map_payload(margin_map(state.robot, spec))}
    if state.pinned is not None:
        out["pinned"] = map_payload(margin_map(state.pinned, spec))
    return out


def phases_key(state: State) -> str:
    return "phases" + state.design_key + repr(state.pinned)


def compute_phases(state: State) -> dict:
    """The verdict per phase of the design (and of the pinned design)."""
    out = {"key": _digest(phases_key(state)), "phases": phases_view(state.robot)}
    if state.pinned is not None:
        out["pinned"] = phases_view(state.pinned)
    return out


def headings_key(state: State) -> str:
    """The curve over headings depends on the point but not on its heading."""
    options = {k: v for k, v in state.options.items() if k != "heading_rad"}
    return "headings" + state.design_key + repr(sorted(options.items())) + repr(state.pinned)


def compute_headings(state: State) -> dict:
    """The margin over every heading at the state's inclination and thickness (and the
    pinned design's), with the library's verdict over them."""
    out = {
        "key": _digest(headings_key(state)),
        "headings": heading_curve(state.robot, state.options),
    }
    if state.pinned is not None:
        out["pinned"] = heading_curve(state.pinned, state.options)
    return out


#: The results the page asks for: endpoint -> (cache key, computation, sends "have").
VIEWS: dict[str, tuple[Callable[[State], str], Callable[[State], dict], bool]] = {
    "point": (point_key, compute_point, False),
    "map": (map_key, compute_map, True),
    "phases": (phases_key, compute_phases, True),
    "headings": (headings_key, compute_headings, True),
}


_UNKNOWN = object()


class Explorer:
    """State of one server: the start design, the cache, the work limiter, the counters."""

    def __init__(self, start_pairs: list[tuple[str, str]] | None = None, workers: int = 2):
        self.start_pairs = list(start_pairs or [])
        self.workers = workers
        self.cache: OrderedDict[str, Any] = OrderedDict()
        self.cache_size = 128
        self.inflight: dict[str, asyncio.Future] = {}
        self.latest: dict[tuple[str, str], int] = {}
        self.stats: Counter = Counter()
        self.compute_ms: dict[str, list[float]] = {}
        self._limiter: asyncio.Semaphore | None = None
        self._lock = threading.Lock()

    @property
    def limiter(self) -> asyncio.Semaphore:
        if self._limiter is None:
            self._limiter = asyncio.Semaphore(self.workers)
        return self._limiter

    # ------------------------------------------------------------------ work

    def _cached(self, key: str):
        with self._lock:
            if key in self.cache:
                self.cache.move_to_end(key)
                return self.cache[key]
        return None

    def _store(self, key: str, value) -> None:
        with self._lock:
            self.cache[key] = value
            while len(self.cache) > self.cache_size:
                self.cache.popitem(last=False)

    def warm_up(self) -> None:
        """Compute the start state's results into the cache (and pay the first call's
        imports), so that the first page shows at once. Runs in a thread of its own."""
        state = read_state(_query(self.start_pairs))
        for endpoint, (key_of, compute, _) in VIEWS.items():
            started = time.perf_counter()
            value = compute(state)
            self.compute_ms.setdefault(f"{endpoint}.warm-up", []).append(
                (time.perf_counter() - started) * 1e3
            )
            self._store(key_of(state), value)

    async def _known(self, endpoint: str, key: str):
        """The result for ``key`` from the cache or from the identical request in flight;
        :data:`_UNKNOWN` when neither has it."""
        cached = self._cached(key)
        if cached is not None:
            self.stats[f"{endpoint}.cached"] += 1
            return cached
        if key in self.inflight:
            self.stats[f"{endpoint}.shared"] += 1
            return await asyncio.shield(self.inflight[key])
        return _UNKNOWN

    async def result(self, request: Request, endpoint: str, key: str, compute: Callable):
        """``compute()`` for ``key``: from the cache, shared with an identical request in
        flight, or run in a worker thread when a worker is free. None: superseded."""
        known = await self._known(endpoint, key)
        if known is not _UNKNOWN:
            return known
        client = request.query_params.get("client")
        seq = request.query_params.get("seq")
        async with self.limiter:
            if self._stale(client, endpoint, seq) or await request.is_disconnected():
                self.stats[f"{endpoint}.superseded"] += 1
                return None
            known = await self._known(endpoint, key)  # computed while this one waited
            if known is not _UNKNOWN:
                return known
            future = asyncio.get_running_loop().create_future()
            self.inflight[key] = future
            started = time.perf_counter()
            try:
                value = await asyncio.to_thread(compute)
            except BaseException as err:
                future.set_exception(err)
                future.exception()  # retrieved: no "never retrieved" warning when unshared
                raise
            finally:
                del self.inflight[key]
            elapsed = (time.perf_counter() - started) * 1e3
            self.compute_ms.setdefault(endpoint, []).append(elapsed)
            self.stats[f"{endpoint}.computed"] += 1
            future.set_result(value)
            self._store(key, value)
            return value

    def _stale(self, client: str | None, endpoint: str, seq: str | None) -> bool:
        if not client or seq is None or not seq.isdigit():
            return False
        return self.latest.get((client, endpoint), -1) > int(seq)

    def note(self, request: Request, endpoint: str) -> None:
        """Count a request and remember the newest sequence number of its page."""
        self.stats[f"{endpoint}.requests"] += 1
        client = request.query_params.get("client")
        seq = request.query_params.get("seq", "")
        if client and seq.isdigit():
            key = (client, endpoint)
            self.latest[key] = max(self.latest.get(key, -1), int(seq))
            if len(self.latest) > 10_000:  # pages that come and go: forget the oldest
                self.latest.pop(next(iter(self.latest)))


def _state(request: Request) -> State:
    return read_state(request.url.query)


def _bad_state(err: StateError) -> JSONResponse:
    return JSONResponse({"errors": err.errors}, status_code=400)


SUPERSEDED = {"superseded": True}


def create_app(
    start_pairs: list[tuple[str, str]] | None = None,
    allowed_hosts: list[str] | None = None,
    workers: int = 2,
    warm_up: bool = False,
) -> Starlette:
    """The explorer as an ASGI app. ``start_pairs``: the design shown when the page has no
    state in its URL (the ``--design`` file's fields that differ from the prototype);
    ``allowed_hosts``: host names answered (default: the loopback names; ``["*"]`` any);
    ``warm_up``: compute the start state's results in a thread at once."""
    ex = Explorer(start_pairs, workers)
    if warm_up:
        threading.Thread(target=ex.warm_up, name="explore-warm-up", daemon=True).start()
    controls = {
        "design": design_controls(),
        "point": point_controls(),
        "outputs": output_controls(),
        "lateral": lateral_controls(),
    }

    async def page(request: Request) -> Response:
        return FileResponse(str(STATIC / "index.html"), headers={"Cache-Control": "no-cache"})

    async def plotly(request: Request) -> Response:
        return FileResponse(
            plotly_js_path(),
            media_type="text/javascript",
            headers={"Cache-Control": "max-age=86400"},
        )

    async def api_controls(request: Request) -> Response:
        return JSONResponse({**controls, "start": _query(ex.start_pairs)})

    def api(endpoint: str):
        key_of, compute, has_key = VIEWS[endpoint]

        async def view(request: Request) -> Response:
            ex.note(request, endpoint)
            try:
                state = _state(request)
            except StateError as err:
                return _bad_state(err)
            key = key_of(state)
            if has_key and request.query_params.get("have") == _digest(key):
                ex.stats[f"{endpoint}.unchanged"] += 1
                return JSONResponse({"unchanged": True, "key": _digest(key)})
            try:  # a design the model refuses: its message, by the key it is about
                value = await ex.result(request, endpoint, key, lambda: compute(state))
            except StateError as err:
                return _bad_state(err)
            return JSONResponse(SUPERSEDED if value is None else value)

        return view

    def _filename(state: State, suffix: str) -> str:
        stem = "".join(
            c if (c.isascii() and c.isalnum()) or c in "-_" else "-" for c in state.robot.name
        )
        return f"{stem or 'design'}{suffix}"

    async def download_design(request: Request) -> Response:
        try:
            state = _state(request)
        except StateError as err:
            return _bad_state(err)
        return Response(
            design_to_toml(state.robot),
            media_type="application/toml",
            headers={"Content-Disposition": f'attachment; filename="{_filename(state, ".toml")}"'},
        )

    async def download_map(request: Request) -> Response:
        suffix = "." + request.path_params["suffix"]
        if suffix not in (".csv", ".nc"):
            return JSONResponse({"error": f"map{suffix}: use map.csv or map.nc"}, status_code=404)
        try:
            state = _state(request)
        except StateError as err:
            return _bad_state(err)
        spec = map_spec(state)

        def compute() -> bytes:
            from ..studies.sweep_files import save

            ds = margin_map(state.robot, spec)
            with tempfile.TemporaryDirectory(prefix="upsidedown-explore-") as tmp:
                path = save(ds, Path(tmp) / f"map{suffix}")
                return path.read_bytes()

        async with ex.limiter:
            data = await asyncio.to_thread(compute)
        media = "text/csv" if suffix == ".csv" else "application/x-netcdf"
        name = _filename(state, f"-traction-margin-map{suffix}")
        return Response(
            data,
            media_type=media,
            headers={"Content-Disposition": f'attachment; filename="{name}"'},
        )

    async def api_stats(request: Request) -> Response:
        timings = {
            name: {
                "count": len(ms),
                "median_ms": sorted(ms)[len(ms) // 2],
                "max_ms": max(ms),
            }
            for name, ms in ex.compute_ms.items()
            if ms
        }
        return JSONResponse({"counts": dict(ex.stats), "compute": timings})

    async def not_found(request: Request, exc: HTTPException) -> Response:
        return JSONResponse({"error": exc.detail}, status_code=exc.status_code)

    async def internal_error(request: Request, exc: Exception) -> Response:
        log.error("internal error on %s", request.url.path, exc_info=exc)
        return JSONResponse(
            {"error": f"internal error: {type(exc).__name__}: {exc}"}, status_code=500
        )

    routes = [
        Route("/", page),
        Route("/vendor/plotly.min.js", plotly),
        Route("/api/controls", api_controls),
        *(Route(f"/api/{name}", api(name)) for name in VIEWS),
        Route("/api/stats", api_stats),
        Route("/download/design.toml", download_design),
        Route("/download/map.{suffix:str}", download_map),
        Mount("/static", StaticFiles(directory=str(STATIC)), name="static"),
    ]
    hosts = list(allowed_hosts or LOOPBACK_HOSTS)
    app = Starlette(
        routes=routes,
        middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=hosts)],
        exception_handlers={HTTPException: not_found, Exception: internal_error},
    )
    app.state.explorer = ex
    return app
