// The page: ask for an object, list where it may be, start a mission, follow it live (server-sent events).
"use strict";

const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";
const ROBOT_RADIUS = 0.34; // metres: half the PR2 base's width, as drawn on the plan

const PHONE = window.matchMedia("(max-width: 700px)"); // one column: the page goes where the user needs it
const HISTORY_POLL = 5000; // ms between looks at the missions (the history, the queue, whether the server is there)

const page = { world: null, concept: null, locations: [], mission: null, events: null, places: new Map() };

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
  let response;
  try {
    response = await fetch(path, options);
  } catch (error) { // the server is gone: say so until it answers again
    connection(false);
    throw error;
  }
  connection(true);
  const body = await response.json();
  return { ok: response.ok, status: response.status, body };
}

function connection(up) {
  $("connection").hidden = up;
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
    select.append(element("option", { value: name }, name));
  }
  select.value = body.default_order;
  explainStrategy();
  placeChoices(body);
  const missions = await refreshHistory();
  const active = missions.find((m) => m.state === "running") || missions.find((m) => m.state === "queued");
  if (active) follow(active);
  else restoreQuery();
  setInterval(() => refreshHistory().catch(() => {}), HISTORY_POLL);
}

function explainStrategy() {
  const name = $("strategy").value;
  $("strategy-help").textContent = `${name}: ${page.world.strategies[name]}.`;
}

// --- where the robot starts and delivers: two lists, and taps on the floor plan ---------------------------
function placeLabel(place) {
  return `${[place.room_number, place.room].filter(Boolean).join(" · ")} — ${place.faces || place.name} (floor ${place.floor})`;
}

function placeChoices(world) {
  for (const place of world.places) page.places.set(place.name, place);
  for (const id of ["start-place", "deliver-place"]) {
    const select = $(id);
    const floors = [...new Set(world.places.map((p) => p.floor))];
    select.append(element("option", { value: "" }, id === "start-place"
      ? "the scenario's start" : "where it starts (the scenario's)"));
    for (const floor of floors) {
      select.append(element("optgroup", { label: `floor ${floor}` },
        ...world.places.filter((p) => p.floor === floor).map((p) => element("option", { value: p.name }, placeLabel(p)))));
    }
    select.addEventListener("change", () => placesChanged(id));
  }
  const floorSelect = $("picker-floor");
  for (const floor of world.floors) floorSelect.append(element("option", { value: floor }, String(floor)));
  floorSelect.value = world.start.floor;
  floorSelect.addEventListener("change", () => showPicker(Number(floorSelect.value)));
  $("places-box").addEventListener("toggle", () => { if ($("places-box").open) showPicker(Number(floorSelect.value)); });
  placesChanged(null);
}

function placesChanged(changed) {
  const start = $("start-place").value, deliver = $("deliver-place").value;
  $("places-summary").textContent = `· from ${start || page.world.start_place || "the scenario's start"}` +
    ` · to ${deliver || start || page.world.start_place || "the start"}`;
  markPicked();
  if (changed === "start-place" && page.concept) listLocations();
  remember();
}

async function showPicker(floor) {
  const response = await fetch(`/api/floors/${floor}.svg`);
  $("picker").innerHTML = await response.text();
  for (const circle of $("picker").querySelectorAll(".place")) {
    circle.addEventListener("click", () => {
      const target = document.querySelector("input[name=pick]:checked").value;
      $(target).value = circle.dataset.place;
      placesChanged(target);
    });
  }
  markPicked();
}

function markPicked() {
  const start = $("start-place").value || page.world.start_place, deliver = $("deliver-place").value;
  for (const circle of $("picker").querySelectorAll(".place")) {
    circle.classList.toggle("start", circle.dataset.place === start);
    circle.classList.toggle("deliver", circle.dataset.place === deliver);
  }
}

// --- what the page was showing survives a reload -----------------------------------------------------------
function remember() {
  const query = new URLSearchParams();
  if ($("term").value.trim()) query.set("object", $("term").value.trim());
  if ($("strategy").value) query.set("strategy", $("strategy").value);
  for (const [key, id] of [["start", "start-place"], ["deliver", "deliver-place"]]) {
    if ($(id).value) query.set(key, $(id).value);
  }
  if (page.mission) query.set("mission", page.mission.id);
  history.replaceState(null, "", `${location.pathname}?${query}`);
}

async function restoreQuery() {
  const query = new URLSearchParams(location.search);
  if (query.get("strategy") && page.world.strategies[query.get("strategy")]) $("strategy").value = query.get("strategy");
  for (const [key, id] of [["start", "start-place"], ["deliver", "deliver-place"]]) {
    if (page.places.has(query.get(key))) $(id).value = query.get(key);
  }
  explainStrategy();
  placesChanged(null);
  if (query.get("object")) await search(query.get("object"));
  if (query.get("mission")) {
    const found = await api(`/api/missions/${encodeURIComponent(query.get("mission"))}`);
    if (found.ok) follow(found.body);
  }
}

// --- the missions: history and queue --------------------------------------------------------------------------
async function refreshHistory() {
  const { body: missions } = await api("/api/missions");
  const newest = [...missions].reverse();
  $("history-count").textContent = `· ${missions.length}` +
    (missions.some((m) => m.state === "queued") ? `, ${missions.filter((m) => m.state === "queued").length} queued` : "");
  $("history").replaceChildren(...newest.map((mission) => {
    const report = mission.report;
    const what = report ? (report.success ? `delivered from ${report.found_in || "?"}` : (report.failure || {}).summary || "failed")
      : mission.error || mission.state;
    const item = element("li", { class: `past ${mission.state}`, "data-id": mission.id },
      element("button", { type: "button", class: "open", onclick: () => follow(mission) },
        element("b", {}, mission.id), " ", element("span", { class: `state ${mission.state}` }, mission.state)),
      element("span", { class: "what" }, ` ${mission.object}: ${what}`));
    if (mission.state === "queued") {
      item.append(element("button", { type: "button", class: "unqueue", onclick: () => cancel(mission.id) }, "Remove"));
    }
    return item;
  }));
  return missions;
}

async function search(term) {
  $("term").value = term;
  remember();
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
  const start = $("start-place").value;
  const listed = await api(`/api/locations?object=${encodeURIComponent(page.concept)}&strategy=${strategy}` +
    (start ? `&start=${encodeURIComponent(start)}` : ""));
  if (!listed.ok) { say(listed.body.error, true); return; }
  page.locations = listed.body;
  const term = $("term").value.trim();
  say(term.toLowerCase() === page.concept.toLowerCase() ? `${page.concept}:` : `“${term}” is a ${page.concept}:`);
  $("summary").textContent = `${page.locations.length} possible locations, in ${strategy} order`;
  $("locations").replaceChildren(...page.locations.map(locationItem));
  $("in-order").disabled = page.locations.length === 0;
  $("results").hidden = false;
  $("results").open = true;
  setButtons(page.mission !== null && !isOver(page.mission.state));
}

function locationItem(location) {
  const view = location.image && !location.image.startsWith("/images/classes/");
  const picture = location.image
    ? element("img", { src: location.image, loading: "lazy", alt: view
      ? (location.kind === "instance" ? `the robot's last view of ${location.id}` : `the robot's last view from ${location.id}`)
      : `what a ${page.concept} looks like` })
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
        fact("cost", `${number(location.path_cost, 1)} m`),
        location.kind === "instance" ? fact("P", "known: by cost alone") : fact("P", number(location.probability, 3)),
        fact("EU", number(location.expected_utility, location.expected_utility >= 10 ? 1 : 4))),
      ...(location.path_cost === 0 ? [element("div", { class: "note" },
        "the robot stands here: U = 1/(atan(0) + 0.01) = 100, so EU is P × 100")] : []),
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
  const request = { object: page.concept, location: locationId, strategy, queue: $("queue").checked };
  if ($("start-place").value) request.start = $("start-place").value;
  if ($("deliver-place").value) request.deliver = $("deliver-place").value;
  const created = await api("/api/missions", {
    method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(request),
  });
  if (created.status === 409) {
    say(`${created.body.error}: following it.`, true);
    const { body } = await api(`/api/missions/${created.body.running}`);
    follow(body);
    return;
  }
  if (!created.ok) { say(created.body.error, true); return; }
  refreshHistory();
  if (created.body.state === "queued" && page.mission && !isOver(page.mission.state)) {
    say(`mission ${created.body.id} is queued behind ${page.mission.id}.`);
    return;
  }
  follow(created.body);
}

async function cancel(missionId) {
  const cancelled = await api(`/api/missions/${missionId}/cancel`, { method: "POST" });
  if (!cancelled.ok) say(cancelled.body.error, true);
  refreshHistory();
}

const isOver = (state) => ["succeeded", "failed", "cancelled"].includes(state);

// --- following a mission ------------------------------------------------------------------------------
function follow(mission) {
  if (page.events) page.events.close();
  page.mission = { ...mission, nodes: new Map(), floor: null, paths: new Map(), candidates: new Set(),
    searched: new Set(), visiting: null, found: null, robot: null, target: null, lastAction: null,
    lastLine: null };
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
  setButtons(!isOver(mission.state));
  $("cancel").hidden = isOver(mission.state);
  $("three-d").hidden = true;
  remember();
  if (PHONE.matches) { // one column: the list folds away and the page goes to the mission
    $("results").open = false;
    requestAnimationFrame(() => $("mission").scrollIntoView({ block: "start" }));
  }
  page.events = new EventSource(mission.events);
  page.events.onmessage = (message) => handle(JSON.parse(message.data));
  page.events.onerror = () => { if (!isOver(page.mission.state)) connection(false); };
  page.events.onopen = () => connection(true);
}

function setState(state) {
  const badge = $("state");
  badge.textContent = state;
  badge.className = `state ${state}`;
  page.mission.state = state;
}

function setButtons(running) { // while a mission runs, a new one can only be queued
  const queue = $("queue").checked;
  for (const button of document.querySelectorAll("button.fetch, #in-order")) button.disabled = running && !queue;
}

function drawTree(tree) { // composites fold (details); the running node's branch is opened and kept in view
  const container = $("tree");
  container.replaceChildren();
  if (!tree) return;
  const build = (node, depth) => {
    const label = element("span", { class: "node", title: node.type }, node.name);
    const nodes = page.mission.nodes.get(node.name) || [];
    nodes.push(label);
    page.mission.nodes.set(node.name, nodes);
    if (!node.children.length) return element("li", {}, label);
    const fold = element("details", depth < 2 ? { open: "" } : {}, element("summary", {}, label),
      element("ul", {}, ...node.children.map((child) => build(child, depth + 1))));
    return element("li", {}, fold);
  };
  container.append(element("ul", {}, build(tree, 0)));
}

function followNode(label) {
  for (let fold = label.closest("details"); fold; fold = fold.parentElement.closest("details")) fold.open = true;
  const box = $("tree");
  const top = label.offsetTop - box.offsetTop;
  if (top < box.scrollTop || top > box.scrollTop + box.clientHeight - 20) box.scrollTop = top - box.clientHeight / 3;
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

const REASONS = { // a failure's reason in a person's words
  "not detected": "nothing there", "logo mismatch": "another logo (or none legible)", "unreachable": "out of the arm's reach",
  "no path": "no way there", "blocked": "the way was blocked", "elevator failed": "the elevator did not come",
  "grasp failed": "the grasp failed", "interrupted": "stopped by the user", "terminated": "stopped with the server",
};
const reason = (r) => REASONS[r] || r;

function note(record, text, key = null) {
  // One line per event; a record with the same key as the line before (another view of the same look) updates it
  const log = $("log");
  const mission = page.mission;
  const line = element("li", {}, element("span", { class: "t" }, `${number(record.sim_time, 1)} s`), text);
  if (key !== null && mission.lastLine && mission.lastLine.key === key) mission.lastLine.item.replaceWith(line);
  else log.append(line);
  mission.lastLine = { key, item: line };
  log.scrollTop = log.scrollHeight;
}

function placeWords(name) {
  const place = page.places.get(name);
  return place ? `${place.room_number ? `${place.room_number} ` : ""}${place.room} (floor ${place.floor})` : name;
}

function actionWords(record) {
  // The running leaf in a person's words: what it does, where, how far is left
  const mission = page.mission;
  const action = (record.action || "").split(" / ").pop().toLowerCase();
  const target = mission.target;
  const there = target ? `${target.room || target.name} on floor ${target.floor}` : "the next place";
  const robot = record.robot;
  const left = target && robot && robot.floor === target.floor && target.x !== undefined
    ? `, ${Math.round(Math.hypot(target.x - robot.x, target.y - robot.y))} m left` : "";
  if (action.includes("elevator") || action.includes("ride")) return `riding the elevator${target ? ` to floor ${target.floor}` : ""}`;
  if (action.includes("stance")) return `finding where to stand to reach the ${mission.object}`;
  if (action.startsWith("drive") || action.includes("go to") || action.includes("navigate"))
    return mission.holding ? `carrying the ${mission.object} back${left}` : `driving to ${there}${left}`;
  if (action.includes("perceive") || action.includes("look")) return `looking for the ${mission.object} at ${there}`;
  if (action.includes("grasp") || action.includes("pick")) return `picking up the ${mission.object}`;
  if (action.includes("put") || action.includes("place")) return `putting the ${mission.object} down`;
  if (action.includes("open")) return "opening a door or drawer";
  if (action.includes("close")) return "closing a door or drawer";
  if (action.includes("rank") || action.includes("query")) return "working out where to look";
  return record.feedback || record.action;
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
        if (record.status === "RUNNING") followNode(label);
      }
      break;
    }
    case "progress": {
      if (mission.state === "queued") setState("running");
      const words = actionWords(record);
      $("action").textContent = words;
      if (record.action !== mission.lastAction) { // a new action: one line of the whole mission's log
        mission.lastAction = record.action;
        note(record, words);
      }
      const percent = /\((\d+)%\)$/.exec(record.feedback || ""); // RobotActionLeaf's "doing (40%)"
      $("bar-fill").style.width = percent ? `${percent[1]}%` : "0";
      $("where").textContent = `${record.room || "between rooms"} · floor ${record.robot ? record.robot.floor : "?"}` +
        ` · ${number(record.sim_time, 1)} s simulated · tick ${record.tick}`;
      break;
    }
    case "setup": note(record, `setting up: ${record.stage}`, "setup"); $("action").textContent = `setting up: ${record.stage}`; break;
    case "decision": decision(record); break;
    case "arrived": note(record, `arrived at ${placeWords(record.candidate)}`); break;
    case "perception": {
      if (record.picture) {
        $("camera").src = record.picture;
        $("camera").hidden = false;
        $("no-camera").hidden = true;
        $("camera-caption").textContent = `at ${record.candidate}: ${record.detections.length} detected`;
      }
      const seen = record.detections.length
        ? record.detections.map((d) => d.object_class + (d.logo ? ` (${d.logo})` : "")).join(", ") : "nothing yet";
      mission.views = mission.lastLine && mission.lastLine.key === `look ${record.candidate}` ? mission.views + 1 : 1;
      note(record, `looked at ${record.candidate}: ${seen} (${mission.views} view${mission.views > 1 ? "s" : ""})`,
        `look ${record.candidate}`);
      break;
    }
    case "miss": note(record, `missed at ${record.candidate}: no ${record.object_class} there ` +
      `(a view this close sees one ${Math.round(100 * record.reliability)}% of the time)`); break;
    case "observation": note(record, `recorded ${record.instance} in ${record.room}`); break;
    case "failure": note(record, `${record.leaf.split(" / ").pop()}: ${reason(record.reason)}${record.detail ? ` (${record.detail})` : ""}`); break;
    case "cancelled": note(record, `stopped: ${record.action || record.leaf}`); break;
    case "meshcat": {
      $("meshcat").src = record.url;
      $("meshcat-link").href = record.url;
      $("meshcat-view").hidden = false;
      threeD(record.url);
      break;
    }
    case "end": finish(record); break;
    default: break;
  }
}

function threeD(url) {
  $("three-d").href = url;
  $("three-d").hidden = false;
}

function decision(record) {
  const mission = page.mission;
  if (record.decision === "ranking" || record.decision === "picked location" || record.decision === "re-ranked") {
    for (const row of record.candidates) mission.candidates.add(row.place);
    const count = record.candidates.length;
    if (record.decision !== "re-ranked") note(record, `${record.leaf.split(" / ").pop()}: ${count} candidate${count === 1 ? "" : "s"}`);
  } else if (record.decision === "visit") {
    if (mission.visiting) mission.searched.add(mission.visiting);
    mission.visiting = record.candidate.place;
    const place = page.places.get(record.candidate.place);
    mission.target = { ...record.candidate, ...(place ? { x: place.x, y: place.y } : {}) };
    note(record, `next: ${record.candidate.name} (${record.candidate.room}, floor ${record.candidate.floor})`);
  } else if (record.decision === "found") {
    mission.found = mission.visiting;
    mission.holding = true;
    mission.target = null;
    note(record, `found ${record.instance} in ${record.room}`);
  } else if (record.decision === "exhausted") {
    note(record, `${record.strategy}: searched all ${record.visited.length}`);
  }
  redrawOverlay();
}

function grouped(attempts) {
  // The attempts by how they ended: one line per outcome, the places behind a fold
  const groups = new Map();
  for (const attempt of attempts) {
    const words = attempt.outcome === "found" ? "found" : reason(attempt.outcome);
    groups.set(words, [...(groups.get(words) || []), attempt.candidate]);
  }
  if (!groups.size) return "nothing";
  return element("div", {}, ...[...groups].map(([words, names]) => names.length === 1
    ? element("div", {}, `${words}: ${names[0]}`)
    : element("details", { class: "group" }, element("summary", {}, `${words}: ${names.length} places`),
      element("p", {}, names.join(", ")))));
}

function finish(record) {
  page.events.close();
  connection(true);
  setState(record.state);
  setButtons(false);
  $("cancel").hidden = true;
  $("bar-fill").style.width = "0";
  refreshHistory().catch(() => {});
  if (page.concept) listLocations(); // what the mission saw and missed, in the list
  const report = record.report;
  page.mission.report = report;
  const box = $("report");
  box.className = `report ${record.state}`;
  box.hidden = false;
  if (!report) {
    $("action").textContent = record.state === "cancelled" ? "cancelled" : "the mission ended without a report";
    box.replaceChildren(element("h3", {}, record.state === "cancelled" ? "Cancelled" : "No report"),
      element("p", {}, record.error || ""));
    return;
  }
  const title = report.success ? "Delivered" : record.state === "cancelled" ? "Cancelled" : "Failed";
  $("action").textContent = report.success ? `delivered ${report.object}` : title.toLowerCase();
  note({ sim_time: report.sim_time }, title.toLowerCase());
  const rows = [
    ["object", report.object || report.object_class], ["found in", report.found_in || "–"],
    ["rooms visited", report.rooms_visited.join(", ") || "none"],
    ["travelled", `${number(report.travel_distance, 1)} m, ${report.elevator_rides} elevator rides`],
    ["time", `${number(report.sim_time, 1)} s simulated, ${number(report.wall_time, 1)} s wall`],
    ["searched", grouped(report.attempts)],
  ];
  if (report.failure) { // the report's fields: the reason, where in the mission, and what else it said
    const failure = report.failure;
    rows.push(["why", reason(failure.reason) + (failure.detail ? ` (${failure.detail})` : "")]);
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
    threeD(replay);
  }
  box.replaceChildren(element("h3", {}, title),
    element("dl", {}, ...rows.flatMap(([k, v]) => [element("dt", {}, k), element("dd", {}, v)]),
      element("dt", {}, "files"), files));
}

// --- wiring ---------------------------------------------------------------------------------------------
$("search").addEventListener("submit", (event) => { event.preventDefault(); search($("term").value.trim()); });
$("strategy").addEventListener("change", () => { explainStrategy(); remember(); if (page.concept) listLocations(); });
$("in-order").addEventListener("click", () => start(null));
$("cancel").addEventListener("click", () => cancel(page.mission.id));
$("queue").addEventListener("change", () => setButtons(page.mission !== null && !isOver(page.mission.state)));
loadWorld();
