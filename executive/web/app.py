"""The web application: the page, its JSON API and the mission's server-sent events (Starlette).

    GET  /                               the page (static/index.html)
    GET  /api/world                      the scenario: building, floors, the robot's start, strategies
    GET  /api/objects?q=mug              the concept a word names (404 with near terms if none)
    GET  /api/locations?object=Cup&strategy=paper-eu   the possible locations, in the strategy's order
    POST /api/missions {"object", "location": ID | null, "strategy"?, "start"?, "deliver"?, "queue"?}
                                         201 with the mission; 409 while one runs, unless "queue": true
    GET  /api/missions                   every mission of this runs directory (earlier servers' too), queued ones
    POST /api/missions/{id}/cancel       stop it (its report says interrupted; state cancelled) or unqueue it
    GET  /api/missions/{id}              state (queued, running, succeeded, failed), progress, report, tree
    GET  /api/missions/{id}/events       text/event-stream: every event so far, then live, then "end"
    GET  /api/floors/{floor}.svg         the floor plan
    GET  /images/instances/{name}.png    the latest camera crop of a known instance
    GET  /images/places/{name}.png       the latest camera view from a place
    GET  /images/classes/{name}.png      the rendered model of an object class
    GET  /runs/{id}/{file}               a mission's run folder (camera images, report.json, events.jsonl)
A bad request gets a 4xx answer {"error": "...", "field": "..."} naming what was wrong. Nothing outside the
static assets and the missions' run folders is ever served. Beyond loopback every route needs the server's
token, and no page of another origin may change state (executive/web/auth.py).
"""
from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import re
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, AsyncIterator, Callable, TypeVar

from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.middleware import Middleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from executive.errors import InputError
from executive.mission.runner import RobotFactory
from executive.web.appearance import ClassImages, InstanceImages
from executive.web.auth import AccessControl, AccessPolicy
from executive.web.floor_plan import floor_plan_svg
from executive.web.locations import USER_ORDERS, Location, UnknownObjectTermError
from executive.web.missions import Mission, MissionBusyError, MissionManager, MissionOverError, WorldSource
from executive.web.world import World
from knowledge.package_data import shipped_path
from knowledge.search_strategies import __doc__ as STRATEGIES_DOC
from knowledge.semantic_map import UnknownTermError

log = logging.getLogger(__name__)

STATIC = shipped_path("executive.web", "static")
KEEP_ALIVE = 15.0  # seconds between comments on an idle event stream (proxies close silent connections)
MISSION_FIELDS = ("object", "location", "strategy", "start", "deliver", "queue")
T = TypeVar("T")


@dataclass(frozen=True)
class ServeConfig:
    source: WorldSource
    runs_dir: Path
    meshcat: bool = False  # Meshcat for each mission (the 3-D panel); only where DRAKE_ALLOW_NETWORK allows it
    robot_factory: RobotFactory | None = None  # None: the Drake simulation; tests pass the fake robot's
    access: AccessPolicy = AccessPolicy()  # open (loopback); a token for any other address (web/auth.py)


class ApiError(Exception):
    """A bad request: the status, the message and the field (query parameter or body key) at fault."""

    def __init__(self, status: int, message: str, field: str | None = None, **extra: Any):
        super().__init__(message)
        self.status, self.message, self.field, self.extra = status, message, field, extra

    def response(self) -> JSONResponse:
        return JSONResponse({"error": self.message, "field": self.field, **self.extra}, status_code=self.status)


def strategy_descriptions() -> dict[str, str]:
    """Each order's description, from knowledge/search_strategies.py's own list (an entry's continuation
    lines are indented further than its name)."""
    descriptions: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in STRATEGIES_DOC.splitlines():
        words = line.split()
        if line.startswith("  ") and not line.startswith("   ") and words:
            current = descriptions.setdefault(words[0], []) if words[0] in USER_ORDERS else None
            if current is not None:
                current.extend(words[1:])
        elif line.startswith("   ") and current is not None:
            current.extend(words)
        else:
            current = None
    return {name: in_words(" ".join(descriptions.get(name, []))) for name in USER_ORDERS}


def in_words(text: str) -> str:
    """A description for the page: the module's constants it names by their values, no references to code."""
    import knowledge.search_strategies as strategies

    text = re.sub(r"\s*\(see `[^`]*`\)", "", text)
    return re.sub(r"\b[A-Z][A-Z_]+\b", lambda m: str(getattr(strategies, m.group(0), m.group(0))), text)


class Server:
    """The application's state: the world's knowledge (in its own thread), the missions, the images."""

    def __init__(self, config: ServeConfig):
        """Loads the world in the knowledge thread, where its SQLite connection must stay (bad input raises)."""
        self.config = config
        self.knowledge_thread = ThreadPoolExecutor(1, thread_name_prefix="knowledge")
        try:
            self.world = self.knowledge_thread.submit(World.load, config.source).result()
        except BaseException:
            self.knowledge_thread.shutdown()
            raise
        self._answers: dict[tuple[str, ...], Any] = {}
        self._answers_of: World | None = None  # the world `_answers` hold answers of
        self._reloading: Future | None = None  # the reload after the latest mission, until it is done
        self.closing = False
        self.instance_images = InstanceImages()
        self.class_images = ClassImages(self.world.kb.map.hierarchy)
        self.missions = MissionManager(config.source, config.runs_dir, meshcat=config.meshcat,
                                       robot_factory=config.robot_factory, on_finished=self._mission_finished)
        for mission in self.missions.missions():
            self.instance_images.add_run(mission.run_dir)

    @property
    def default_order(self) -> str:
        """The scenario's order where a user may choose it (not the oracle), else the paper's."""
        order = self.world.setup.scenario.order
        return order if order in USER_ORDERS else USER_ORDERS[0]

    async def knowledge(self, work: Callable[[World], T]) -> T:
        """Run `work(world)` in the knowledge thread."""
        world = self.world
        return await asyncio.get_running_loop().run_in_executor(self.knowledge_thread, lambda: work(world))

    async def answer(self, key: tuple[str, ...], work: Callable[[World], T]) -> T:
        """`work(world)`'s answer, computed once per world in the knowledge thread (a concept, a list): the
        robot's start is fixed and the world changes only by a reload, so a repeated question costs no thread
        hop (which, on a busy machine, is most of a request's time)."""
        if self._reloading is not None and not self._reloading.done():  # a mission's knowledge on its way in
            await asyncio.wrap_future(self._reloading)
        world = self.world
        if self._answers_of is not world:
            self._answers, self._answers_of = {}, world
        if key not in self._answers:
            self._answers[key] = await self.knowledge(work)
        return self._answers[key]

    def stopping(self) -> None:
        """The server is about to stop (a signal): the running mission stops now; nothing is reloaded after it."""
        self.closing = True
        self.missions.signal_stop()

    def _mission_finished(self, mission: Mission) -> None:
        self.instance_images.add_run(mission.run_dir)
        if not self.closing:  # a mission stopped with the server: the knowledge thread is going away
            self._reloading = self.knowledge_thread.submit(self._reload)

    def _reload(self) -> None:
        """What the mission learnt (the shared experience store) into the next lists; the old store closed."""
        try:
            world = World.load(self.config.source)
        except Exception:  # noqa: BLE001 - the old knowledge serves on
            log.exception("reloading the knowledge failed; the lists stay as they were")
            return
        old, self.world = self.world, world
        old.close()

    def image_url(self, location: Location, concept: str) -> str | None:
        """A known instance's latest crop, else a place's latest view, else the class's model."""
        place = location.kind != "instance"
        version = self.instance_images.version(location.id, place)
        if version is not None:
            return f"/images/{'places' if place else 'instances'}/{location.id}.png?v={version}"
        modelled = self.class_images.modelled_class(concept)
        return f"/images/classes/{modelled}.png?v={self.class_images.digest}" if modelled is not None else None

    def close(self) -> None:
        self.closing = True
        self.missions.stop_all()
        self.class_images.close()
        self.knowledge_thread.submit(self.world.close)
        self.knowledge_thread.shutdown(wait=True)


def _server(request: Request) -> Server:
    return request.app.state.server


def _query(request: Request, name: str, required: bool = True) -> str | None:
    value = request.query_params.get(name)
    if value is not None and not value.strip():
        raise ApiError(400, f"'{name}' must not be empty", name)
    if value is None and required:
        raise ApiError(400, f"the query parameter '{name}' is missing", name)
    return value


def _order(value: str | None, field: str, default: str) -> str:
    if value is None:
        return default
    if value not in USER_ORDERS:
        raise ApiError(400, f"unknown strategy '{value}' (known: {', '.join(USER_ORDERS)})", field,
                       known=list(USER_ORDERS))
    return value


async def _concept(server: Server, term: str, field: str, status: int) -> str:
    try:
        return await server.answer(("concept", term), lambda world: world.concept(term))
    except UnknownObjectTermError as error:
        raise ApiError(status, str(error), field, suggestions=error.suggestions) from None


# --- the API ---------------------------------------------------------------------------------------
async def index(request: Request) -> Response:
    return FileResponse(STATIC / "index.html")


async def world_info(request: Request) -> Response:
    server = _server(request)
    info = await server.knowledge(lambda world: world.info())
    return JSONResponse({**info, "default_order": server.default_order, "strategies": strategy_descriptions(),
                         "meshcat": server.config.meshcat})


async def objects(request: Request) -> Response:
    term = _query(request, "q")
    assert term is not None
    return JSONResponse({"query": term, "concept": await _concept(_server(request), term, "q", 404)})


async def locations(request: Request) -> Response:
    server = _server(request)
    term = _query(request, "object")
    assert term is not None
    order = _order(_query(request, "strategy", required=False), "strategy", server.default_order)
    concept = await _concept(server, term, "object", 404)
    start = await _place(server, _query(request, "start", required=False), "start")
    rows = await server.answer(("locations", concept, order, start or ""),
                               lambda world: world.locations(concept, order, start))
    return JSONResponse([replace(row, image=server.image_url(row, concept)).to_json() for row in rows])


async def list_missions(request: Request) -> Response:
    return JSONResponse([mission.to_json() for mission in _server(request).missions.missions()])


async def _place(server: Server, name: str | None, field: str) -> str | None:
    """A place of the map the user chose (to start or deliver at); 400 naming the field if it is none."""
    if name is None:
        return None
    if not isinstance(name, str) or name not in await server.answer(("places",), lambda world: world.place_names()):
        raise ApiError(400, f"'{field}' must be a place of the map (see /api/world's places), got {name!r}", field)
    return name


async def cancel_mission(request: Request) -> Response:
    mission = _mission(request)
    try:
        _server(request).missions.cancel(mission.id)
    except MissionOverError as over:
        raise ApiError(409, str(over), "id") from None
    return JSONResponse(mission.to_json(), status_code=202)


async def create_mission(request: Request) -> Response:
    server = _server(request)
    try:
        body = json.loads(await request.body())
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise ApiError(400, f"the body is not JSON ({error})", "body") from None
    if not isinstance(body, dict):
        raise ApiError(400, 'the body must be a JSON object {"object": ..., "location": ...}', "body")
    for key in body:
        if key not in MISSION_FIELDS:
            raise ApiError(400, f"unknown field '{key}' (known: {', '.join(MISSION_FIELDS)})", key)
    term, location = body.get("object"), body.get("location")
    if not isinstance(term, str) or not term.strip():
        raise ApiError(400, "'object' must be a non-empty string (a term or concept, e.g. mug)", "object")
    if location is not None and not isinstance(location, str):
        raise ApiError(400, "'location' must be a location id from /api/locations, or null", "location")
    strategy = body.get("strategy")
    if strategy is not None and not isinstance(strategy, str):
        raise ApiError(400, "'strategy' must be a string", "strategy")
    order = _order(strategy, "strategy", server.default_order)
    queue = body.get("queue", False)
    if not isinstance(queue, bool):
        raise ApiError(400, "'queue' must be true or false", "queue")
    start = await _place(server, body.get("start"), "start")
    deliver = await _place(server, body.get("deliver"), "deliver")
    concept = await _concept(server, term, "object", 400)

    def plan(world: World) -> dict[str, Any]:
        if location is not None and location not in {row.id for row in world.locations(concept, order, start)}:
            raise ApiError(400, f"'{location}' is not a possible location of {concept} "
                                f"(see /api/locations?object={concept})", "location")
        return world.mission_tree(concept, location, order)

    tree = await server.knowledge(plan)
    try:
        mission = server.missions.start(concept, location, order, tree, start=start, deliver=deliver, queue=queue)
    except MissionBusyError as busy:
        raise ApiError(409, str(busy), None, running=busy.running.id) from None
    return JSONResponse(mission.to_json(), status_code=201, headers={"Location": f"/api/missions/{mission.id}"})


def _mission(request: Request) -> Mission:
    mission_id = request.path_params["id"]
    mission = _server(request).missions.get(mission_id)
    if mission is None:
        raise ApiError(404, f"no mission '{mission_id}'", "id")
    return mission


async def mission_detail(request: Request) -> Response:
    return JSONResponse(_mission(request).to_json())


def _sse(record: dict[str, Any]) -> str:
    head = f"id: {record['seq']}\n" if "seq" in record else ""
    return f"{head}data: {json.dumps(record, default=str)}\n\n"


async def mission_events(request: Request) -> Response:
    """Every record so far (after Last-Event-ID, for a browser that reconnects), then the live ones."""
    mission = _mission(request)
    header = request.headers.get("last-event-id", "0") or "0"
    if not header.isdigit():
        raise ApiError(400, f"Last-Event-ID must be a record number, got '{header}'", "Last-Event-ID")
    seen = int(header)
    queue: asyncio.Queue = asyncio.Queue()
    backlog = mission.backlog()
    mission.subscribers.add(queue)  # no await since the backlog was taken: nothing falls between the two

    async def stream() -> AsyncIterator[str]:
        try:
            for record in backlog:
                if record["seq"] > seen:
                    yield _sse(record)
            if mission.finished:
                return
            if mission.progress is not None:
                yield _sse(mission.progress)
            while True:
                try:
                    record = await asyncio.wait_for(queue.get(), KEEP_ALIVE)
                except asyncio.TimeoutError:
                    yield ": keep-alive\n\n"
                    continue
                yield _sse(record)
                if record["kind"] == "end":
                    return
        finally:
            mission.subscribers.discard(queue)

    return StreamingResponse(stream(), media_type="text/event-stream",
                             headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"})


async def floor_plan(request: Request) -> Response:
    text = request.path_params["floor"]
    try:
        floor = int(text)
    except ValueError:
        raise ApiError(400, f"the floor must be a floor number, got '{text}'", "floor") from None
    try:
        svg = await _server(request).knowledge(lambda world: floor_plan_svg(world.kb.map, floor))
    except UnknownTermError as error:
        raise ApiError(404, str(error), "floor") from None
    return Response(svg, media_type="image/svg+xml")


async def instance_image(request: Request) -> Response:
    """A known instance's latest crop, or (under /images/places/) a place's latest camera view."""
    name, place = request.path_params["name"], request.url.path.startswith("/images/places/")
    png = _server(request).instance_images.png(name, place)
    if png is None:
        raise ApiError(404, f"no camera image of '{name}' yet", "name")
    return Response(png, media_type="image/png", headers={"Cache-Control": "max-age=3600"})


async def class_image(request: Request) -> Response:
    server, name = _server(request), request.path_params["name"]
    if server.class_images.modelled_class(name) != name:
        raise ApiError(404, f"no model of the class '{name}'", "name")
    try:
        path = await server.class_images.rendered(name)
    except RuntimeError as error:
        raise ApiError(503, str(error), "name") from None
    return FileResponse(path, media_type="image/png", headers={"Cache-Control": "max-age=86400"})


async def run_file(request: Request) -> Response:
    """A file of a mission's run folder, and nothing else: no way out of it, no hidden files."""
    mission = _mission(request)
    relative = request.path_params["path"]
    folder = mission.run_dir.resolve()
    target = (folder / relative).resolve()
    if not target.is_relative_to(folder) or any(part.startswith(".") for part in target.relative_to(folder).parts):
        raise ApiError(404, f"no file '{relative}' in mission {mission.id}", "path")
    if not target.is_file():
        raise ApiError(404, f"no file '{relative}' in mission {mission.id}", "path")
    return FileResponse(target)


async def _api_error(request: Request, error: Exception) -> Response:
    assert isinstance(error, ApiError)
    return error.response()


async def _http_error(request: Request, error: Exception) -> Response:
    assert isinstance(error, HTTPException)
    return JSONResponse({"error": error.detail, "field": None}, status_code=error.status_code)


def create_app(config: ServeConfig) -> Starlette:
    """The application; the world is loaded (and checked: InputError for bad input) before it is returned."""
    from executive.mission.scenario import ScenarioError

    config.runs_dir.mkdir(parents=True, exist_ok=True)
    try:
        server = Server(config)
    except ScenarioError as error:
        raise InputError(str(error)) from None

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        server.missions.attach(asyncio.get_running_loop())
        try:
            yield
        finally:
            await asyncio.get_running_loop().run_in_executor(None, server.close)

    routes = [
        Route("/", index),
        Route("/api/world", world_info),
        Route("/api/objects", objects),
        Route("/api/locations", locations),
        Route("/api/missions", list_missions, methods=["GET"]),
        Route("/api/missions", create_mission, methods=["POST"]),
        Route("/api/missions/{id}", mission_detail),
        Route("/api/missions/{id}/cancel", cancel_mission, methods=["POST"]),
        Route("/api/missions/{id}/events", mission_events),
        Route("/api/floors/{floor}.svg", floor_plan),
        Route("/images/instances/{name}.png", instance_image),
        Route("/images/places/{name}.png", instance_image),
        Route("/images/classes/{name}.png", class_image),
        Route("/runs/{id}/{path:path}", run_file),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    app = Starlette(routes=routes, lifespan=lifespan, middleware=[Middleware(AccessControl, policy=config.access)],
                    exception_handlers={ApiError: _api_error, HTTPException: _http_error})
    app.state.server = server
    return app
