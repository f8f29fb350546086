// The page: ask for an object, list where it may be, start a mission, follow it live (server-sent events).
"use strict";

const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";
const ROBOT_RADIUS = 0.34; // metres: half the PR2 base's width, as drawn on the plan

const page = { world: null, concept: null, locations: [], mission: null, events: null };

function element(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === "class") node.className = value;
    else if (key.startsWith("on")) node.addEventListener(key.slice(2), value);
    else node.setAttribute(key, value);
  }
  for (const child of children) node.append(child);
  return node;
}

async function api(path, options = {}) {
  const response = await fetch(path, options);
  const body = await response.json();
  return { ok: response.ok, status: response.status, body };
}

function say(text, isError = false, suggestions = []) {
  const message = $("message");
  message.replaceChildren(text);
  message.classList.toggle("error", isError);
  for (const word of suggestions) {
    message.append(element("button", { type: "button", class: "suggestion", onclick: () => search(word) }, word));
  }
}

const number = (value, digits) => (value === null || value === undefined ? "–" : Number(value).toFixed(digits));

// --- asking ---------------------------------------------------------------------------------------
async function loadWorld() {
  const { body } = await api("/api/world");
  page.world = body;
  $("world").textContent = `${body.building} · scenario ${body.scenario} · the robot starts on floor ` +
    `${body.start.floor} · search: ${body.strategy}${body.greedy ? " (greedy)" : ""}`;
  const select = $("strategy");
  for (const [name, description] of Object.entries(body.strategies)) {
    select.append(element("option", { value: name, title: description }, name));
  }
  select.value = body.default_order;
  const { body: missions } = await api("/api/missions");
  const active = missions.find((m) => m.state === "queued" || m.state === "running");
  if (active) follow(active);
}

async function search(term) {
  $("term").value = term;
  const found = await api(`/api/objects?q=${encodeURIComponent(term)}`);
  if (!found.ok) {
    $("results").hidden = true;
    say(found.body.error.split("; did you mean")[0] + ".", true, found.body.suggestions || []);
    return;
  }
  page.concept = found.body.concept;
  await listLocations();
}

async function listLocations() {
  const strategy = $("strategy").value;
  const listed = await api(`/api/locations?object=${encodeURIComponent(page.concept)}&strategy=${strategy}`);
  if (!listed.ok) { say(listed.body.error, true); return; }
  page.locations = listed.body;
  const term = $("term").value.trim();
  say(term.toLowerCase() === page.concept.toLowerCase() ? `${page.concept}:` : `“${term}” is a ${page.concept}:`);
  $("summary").textContent = `${page.locations.length} possible locations, in ${strategy} order`;
  $("locations").replaceChildren(...page.locations.map(locationItem));
  $("in-order").disabled = page.locations.length === 0;
  $("results").hidden = false;
}

function locationItem(location) {
  const picture = location.image
    ? element("img", { src: location.image, alt: `what a ${page.concept} looks like`, loading: "lazy" })
    : element("div", { class: "no-image" }, "no image");
  const room = [location.room_number, location.room].filter(Boolean).join(" · ");
  const fact = (label, value) => element("span", {}, `${label} `, element("b", {}, value));
  return element("li", { class: "location", "data-id": location.id },
    picture,
    element("div", {},
      element("div", { class: "title" }, element("span", { class: "rank" }, `${location.rank}.`), room || location.id),
      element("div", { class: "kind" }, location.kind === "instance"
        ? `known ${page.concept} ${location.id}` : `place ${location.id}`),
      element("div", { class: "facts" },
        fact("floor", String(location.floor)), fact("room type", location.room_type || "–"),
        fact("cost", `${number(location.path_cost, 1)} m`), fact("P", number(location.probability, 3)),
        fact("EU", number(location.expected_utility, 4))),
      ...(location.known ? [belief(location)] : [])),
    element("button", { type: "button", class: "fetch", onclick: () => start(location.id) }, "Fetch from here"));
}

function belief(location) {
  // What is believed of the known object of the row (at the list's time): P(still there), when last seen, misses
  const hours = (Date.now() / 1000 - location.last_seen) / 3600;
  const ago = hours < 1 ? `${Math.round(hours * 60)} min` : hours < 48 ? `${number(hours, 1)} h` : `${number(hours / 24, 1)} days`;
  const who = location.kind === "instance" ? "" : `${location.known} `;
  const misses = location.misses_since ? `, missed here ${location.misses_since}× since` : "";
  return element("div", { class: "belief" },
    `${who}still here: P `, element("b", {}, number(location.still_there, 2)),
    ` · last seen ${ago} ago${misses}`);
}

async function start(locationId) {
  const strategy = $("strategy").value;
  const created = await api("/api/missions", {
    method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ object: page.concept, location: locationId, strategy }),
  });
  if (created.status === 409) {
    say(`${created.body.error}: following it.`, true);
    const { body } = await api(`/api/missions/${created.body.running}`);
    follow(body);
    return;
  }
  if (!created.ok) { say(created.body.error, true); return; }
  follow(created.body);
}

// --- following a mission ------------------------------------------------------------------------------
function follow(mission) {
  if (page.events) page.events.close();
  page.mission = { ...mission, nodes: new Map(), floor: null, paths: new Map(), candidates: new Set(),
    searched: new Set(), visiting: null, found: null, robot: null };
  document.querySelector("main").classList.add("with-mission");
  $("mission").hidden = false;
  $("mission-id").textContent = mission.id;
  $("report").hidden = true;
  $("log").replaceChildren();
  $("camera").hidden = true;
  $("no-camera").hidden = false;
  $("meshcat-view").hidden = true;
  setState(mission.state);
  drawTree(mission.tree);
  showFloor(page.world.start.floor);
  setButtons(true);
  page.events = new EventSource(mission.events);
  page.events.onmessage = (message) => handle(JSON.parse(message.data));
}

function setState(state) {
  const badge = $("state");
  badge.textContent = state;
  badge.className = `state ${state}`;
  page.mission.state = state;
}

function setButtons(running) {
  for (const button of document.querySelectorAll("button.fetch, #in-order")) button.disabled = running;
}

function drawTree(tree) {
  const container = $("tree");
  container.replaceChildren();
  if (!tree) return;
  const build = (node) => {
    const label = element("span", { class: "node", title: node.type }, node.name);
    const nodes = page.mission.nodes.get(node.name) || [];
    nodes.push(label);
    page.mission.nodes.set(node.name, nodes);
    const item = element("li", {}, label);
    if (node.children.length) item.append(element("ul", {}, ...node.children.map(build)));
    return item;
  };
  container.append(element("ul", {}, build(tree)));
}

async function showFloor(floor) {
  if (page.mission.floor === floor) return;
  page.mission.floor = floor;
  $("plan-floor").textContent = `(floor ${floor})`;
  const response = await fetch(`/api/floors/${floor}.svg`);
  $("plan").innerHTML = await response.text();
  redrawOverlay();
}

function redrawOverlay() {
  const mission = page.mission;
  const svg = $("plan").querySelector("svg");
  if (!svg) return;
  for (const circle of svg.querySelectorAll(".place")) {
    const name = circle.dataset.place;
    circle.classList.toggle("candidate", mission.candidates.has(name));
    circle.classList.toggle("searched", mission.searched.has(name));
    circle.classList.toggle("visiting", mission.visiting === name);
    circle.classList.toggle("found", mission.found === name);
  }
  const overlay = svg.querySelector("#overlay");
  overlay.replaceChildren();
  const path = mission.paths.get(mission.floor) || [];
  if (path.length > 1) {
    const line = document.createElementNS(SVG, "polyline");
    line.setAttribute("class", "path");
    line.setAttribute("points", path.map(([x, y]) => `${x},${-y}`).join(" "));
    overlay.append(line);
  }
  if (mission.robot && mission.robot.floor === mission.floor) {
    const { x, y, yaw } = mission.robot;
    const body = document.createElementNS(SVG, "circle");
    body.setAttribute("class", "robot");
    body.setAttribute("cx", x); body.setAttribute("cy", -y); body.setAttribute("r", ROBOT_RADIUS);
    const heading = document.createElementNS(SVG, "line");
    heading.setAttribute("class", "heading");
    heading.setAttribute("x1", x); heading.setAttribute("y1", -y);
    heading.setAttribute("x2", x + ROBOT_RADIUS * Math.cos(yaw)); heading.setAttribute("y2", -(y + ROBOT_RADIUS * Math.sin(yaw)));
    overlay.append(body, heading);
  }
}

function moveRobot(robot) {
  if (!robot) return;
  const mission = page.mission;
  mission.robot = robot;
  const path = mission.paths.get(robot.floor) || [];
  const last = path[path.length - 1];
  if (!last || last[0] !== robot.x || last[1] !== robot.y) path.push([robot.x, robot.y]);
  mission.paths.set(robot.floor, path);
  if (robot.floor !== mission.floor) showFloor(robot.floor);
  else redrawOverlay();
}

function note(record, text) {
  const log = $("log");
  log.append(element("li", {}, element("span", { class: "t" }, `${number(record.sim_time, 1)} s`), text));
  log.scrollTop = log.scrollHeight;
}

function handle(record) {
  const mission = page.mission;
  moveRobot(record.robot);
  switch (record.kind) {
    case "state": setState(record.state); break;
    case "status": {
      if (mission.state === "queued") setState("running");
      for (const label of mission.nodes.get(record.behaviour) || []) {
        label.className = `node ${record.status}`;
        label.replaceChildren(record.behaviour);
        if (record.feedback) label.append(element("span", { class: "feedback" }, record.feedback));
      }
      break;
    }
    case "progress": {
      if (mission.state === "queued") setState("running");
      $("action").textContent = `${record.action}: ${record.feedback || "…"}`;
      const percent = /\((\d+)%\)$/.exec(record.feedback || ""); // RobotActionLeaf's "doing (40%)"
      $("bar-fill").style.width = percent ? `${percent[1]}%` : "0";
      $("where").textContent = `${record.room || "between rooms"} · floor ${record.robot ? record.robot.floor : "?"}` +
        ` · ${number(record.sim_time, 1)} s simulated · tick ${record.tick}`;
      break;
    }
    case "setup": note(record, `setting up: ${record.stage}`); $("action").textContent = `setting up: ${record.stage}`; break;
    case "decision": decision(record); break;
    case "arrived": note(record, `arrived at ${record.candidate} (${record.room})`); break;
    case "perception": {
      if (record.picture) {
        $("camera").src = record.picture;
        $("camera").hidden = false;
        $("no-camera").hidden = true;
        $("camera-caption").textContent = `at ${record.candidate}: ${record.detections.length} detected`;
      }
      note(record, `looked at ${record.candidate}: ${record.detections.length
        ? record.detections.map((d) => d.object_class + (d.logo ? ` (${d.logo})` : "")).join(", ") : "nothing"}`);
      break;
    }
    case "observation": note(record, `recorded ${record.instance} in ${record.room}`); break;
    case "failure": note(record, `${record.leaf}: ${record.reason}${record.detail ? ` (${record.detail})` : ""}`); break;
    case "meshcat": {
      $("meshcat").src = record.url;
      $("meshcat-link").href = record.url;
      $("meshcat-view").hidden = false;
      break;
    }
    case "end": finish(record); break;
    default: break;
  }
}

function decision(record) {
  const mission = page.mission;
  if (record.decision === "ranking" || record.decision === "picked location" || record.decision === "re-ranked") {
    for (const row of record.candidates) mission.candidates.add(row.place);
    note(record, `${record.leaf}: ${record.candidates.length} candidates`);
  } else if (record.decision === "visit") {
    if (mission.visiting) mission.searched.add(mission.visiting);
    mission.visiting = record.candidate.place;
    note(record, `next: ${record.candidate.name} (${record.candidate.room}, floor ${record.candidate.floor})`);
  } else if (record.decision === "found") {
    mission.found = mission.visiting;
    note(record, `found ${record.instance} in ${record.room}`);
  }
  redrawOverlay();
}

function finish(record) {
  page.events.close();
  setState(record.state);
  setButtons(false);
  $("bar-fill").style.width = "0";
  const report = record.report;
  const box = $("report");
  box.className = `report ${record.state}`;
  box.hidden = false;
  if (!report) {
    $("action").textContent = "the mission ended without a report";
    box.replaceChildren(element("h3", {}, "No report"), element("p", {}, record.error || ""));
    return;
  }
  $("action").textContent = report.success ? `delivered ${report.object}` : "the mission failed";
  const rows = [
    ["object", report.object || report.object_class], ["found in", report.found_in || "–"],
    ["rooms visited", report.rooms_visited.join(", ") || "none"],
    ["travelled", `${number(report.travel_distance, 1)} m, ${report.elevator_rides} elevator rides`],
    ["time", `${number(report.sim_time, 1)} s simulated, ${number(report.wall_time, 1)} s wall`],
    ["searched", report.attempts.map((a) => `${a.candidate}: ${a.outcome}`).join("; ") || "nothing"],
  ];
  if (report.failure) { // the report's fields: the reason, where in the mission, and what else it said
    const failure = report.failure;
    rows.push(["why", failure.reason + (failure.detail ? ` (${failure.detail})` : "")]);
    if (failure.phase) rows.push(["failed in", [failure.phase, failure.leaf].filter(Boolean).join(" / ")]);
  }
  const files = element("dd", {},
    element("a", { href: `${page.mission.files}report.json`, target: "_blank" }, "report.json"), " · ",
    element("a", { href: `${page.mission.files}events.jsonl`, target: "_blank" }, "events.jsonl"));
  if (report.outputs && report.outputs.replay) { // Meshcat's recording: the live viewer ended with the mission
    const replay = `${page.mission.files}${report.outputs.replay}`;
    files.append(" · ", element("a", { href: replay, target: "_blank" }, "3-D replay"));
    $("meshcat").src = replay;
    $("meshcat-link").href = replay;
    $("meshcat-view").hidden = false;
  }
  box.replaceChildren(element("h3", {}, report.success ? "Delivered" : "Failed"),
    element("dl", {}, ...rows.flatMap(([k, v]) => [element("dt", {}, k), element("dd", {}, v)]),
      element("dt", {}, "files"), files));
}

// --- wiring ---------------------------------------------------------------------------------------------
$("search").addEventListener("submit", (event) => { event.preventDefault(); search($("term").value.trim()); });
$("strategy").addEventListener("change", () => { if (page.concept) listLocations(); });
$("in-order").addEventListener("click", () => start(null));
loadWorld();
