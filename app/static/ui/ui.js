// The analyst's page: a form built from ui/form.json (the API's own ranges), and one
// request per change (v1/ui/analysis) that answers the numbers, the warnings, the
// strength entries and the figure of one analysis. Every URL is relative to the page, so
// the page works under any root path. The task is always sent in SI; English units (lb,
// in) are a matter of input and display only.
"use strict";

(function () {
  const DEBOUNCE_MS = 100;
  const PROBLEM = "application/problem+json";
  const LEVEL = {
    below_action_limit: "good", above_action_limit: "caution",
    above_maximum_permissible_limit: "bad",
    acceptable: "good", critical: "caution", caution: "caution", unacceptable: "bad",
    above_design_limit: "good", between_limits: "caution", below_upper_limit: "bad",
  };
  const state = {
    spec: null, timer: null, controller: null, lastInputAt: null, apiKey: "",
    units: "si", fields: [], labels: {}, analysed: false,
  };
  const $ = (id) => document.getElementById(id);
  const idOf = (pointer) => pointer.replace(/^\//, "").replace(/\//g, "-");
  const words = (code) => String(code).replace(/_/g, " ");

  // a record of each update for anyone measuring the page (the browser test reads it)
  window.sspUi = { updates: 0, cancelled: 0, lastLatencyMs: null, latenciesMs: [] };
  window.sspUi.refresh = () => onInput(); // fatigue.js: its inputs re-analyse too

  const el = window.sspDom.el; // dom.js

  // --- units: the SI value is the field's own (data-si); the shown one follows the units
  function english(unit) {
    return state.units === "english" ? (state.spec.english || {})[unit] || null : null;
  }
  function shownUnit(unit) { const e = english(unit); return e ? e.unit : unit; }
  function toShown(unit, si) { const e = english(unit); return e ? si * e.factor : si; }
  function fromShown(unit, v) { const e = english(unit); return e ? v / e.factor : v; }
  function tidy(x) { return String(Math.round(x * 1000) / 1000); }

  function showField(item) {
    const { f, range, number, unitSpan } = item;
    const e = english(f.unit);
    const lo = toShown(f.unit, f.minimum);
    const hi = toShown(f.unit, f.maximum);
    range.min = String(lo); range.max = String(hi);
    range.step = String(e ? e.step : f.step);
    number.min = String(lo); number.max = String(hi);
    unitSpan.textContent = f.unit ? " (" + shownUnit(f.unit) + ")" : "";
    const si = number.dataset.si;
    if (si !== "") { number.value = tidy(toShown(f.unit, Number(si))); range.value = number.value; }
  }

  function buildForm(spec) {
    const sexes = $("sex-options");
    spec.sex.options.forEach((sex) => {
      const input = el("input", { type: "radio", name: "sex", value: sex, id: "sex-" + sex });
      if (sex === spec.sex.value) input.checked = true;
      input.addEventListener("change", onInput);
      sexes.appendChild(el("label", { for: "sex-" + sex }, [input, document.createTextNode(" " + sex)]));
    });
    const root = $("fields");
    spec.groups.forEach((group) => {
      const set = el("fieldset", { class: "group", id: "group-" + idOf(group.title.toLowerCase().replace(/ /g, "_")) },
        [el("legend", { text: group.title })]);
      group.fields.forEach((f) => {
        const id = idOf(f.pointer);
        state.labels[f.pointer] = group.title + ": " + f.label;
        const unitSpan = el("span", { class: "unit" });
        const label = el("label", { for: "num-" + id, title: f.description }, [
          document.createTextNode(f.label), unitSpan,
        ]);
        const range = el("input", {
          type: "range", id: "range-" + id, value: f.value, "aria-label": f.label + " slider",
        });
        const number = el("input", {
          type: "number", id: "num-" + id, step: "any", value: f.value,
          "data-pointer": f.pointer, "data-si": String(f.value), "aria-describedby": "err-" + id,
        });
        const error = el("span", { class: "field-error", id: "err-" + id, "aria-live": "polite" });
        const item = { f, range, number, unitSpan };
        range.addEventListener("input", () => {
          number.value = range.value;
          number.dataset.si = String(fromShown(f.unit, Number(range.value)));
          onInput();
        });
        number.addEventListener("input", () => {
          const text = number.value.trim();
          if (text !== "" && isFinite(Number(text))) {
            range.value = text;
            number.dataset.si = String(fromShown(f.unit, Number(text)));
          } else {
            number.dataset.si = text === "" ? "" : "NaN";
          }
          onInput();
        });
        set.appendChild(el("div", { class: "field", id: "field-" + id }, [label, range, number, error]));
        state.fields.push(item);
        showField(item);
      });
      root.appendChild(set);
    });
    document.querySelectorAll("input[name=subject-form]").forEach((r) => r.addEventListener("change", () => {
      showSubjectForm(); onInput();
    }));
    showSubjectForm();
    const support = $("support");
    spec.support.options.forEach((name) => {
      const option = el("option", { value: name, text: name === "both" ? "both feet" : name + " foot only" });
      if (name === spec.support.value) option.selected = true;
      support.appendChild(option);
    });
    support.addEventListener("change", onInput);
    document.querySelectorAll("input[name=units]").forEach((r) => r.addEventListener("change", () => {
      state.units = document.querySelector("input[name=units]:checked").value;
      state.fields.forEach(showField);
      if (state.last) showAnswer(state.last);
    }));
    $("api-key").addEventListener("input", (e) => { state.apiKey = e.target.value; onInput(); });
    setUpExtras(spec.endpoints || {});
  }

  function subjectForm() {
    const checked = document.querySelector("input[name=subject-form]:checked");
    return checked ? checked.value : "percentile";
  }

  function showSubjectForm() {
    const forms = state.spec.subject_forms;
    const active = forms[subjectForm()];
    Object.values(forms).flat().forEach((pointer) => {
      $("field-" + idOf(pointer)).hidden = !active.includes(pointer);
    });
  }

  function setAt(obj, pointer, value) {
    const names = pointer.replace(/^\//, "").split("/");
    let node = obj;
    names.slice(0, -1).forEach((n) => { node = node[n] = node[n] || {}; });
    if (value === undefined) delete node[names[names.length - 1]];
    else node[names[names.length - 1]] = value;
  }

  function currentTask() {
    const task = JSON.parse(JSON.stringify(state.spec.task));
    const sex = document.querySelector("input[name=sex]:checked");
    task.subject = { sex: sex ? sex.value : state.spec.sex.value };
    const forms = state.spec.subject_forms;
    const unused = Object.entries(forms).filter(([k]) => k !== subjectForm()).flatMap(([, v]) => v);
    document.querySelectorAll("input[type=number][data-pointer]").forEach((input) => {
      const pointer = input.dataset.pointer;
      if (unused.includes(pointer)) return;
      const si = input.dataset.si;
      // empty: left out, so that the service names the missing field; not a number: sent
      // as it is written, so that the service names it
      const text = input.value.trim();
      setAt(task, pointer, si === "" ? undefined : si === "NaN" ? text : Number(si));
    });
    task.options = Object.assign({}, task.options || {}, { support: $("support").value });
    if (window.sspFatigue) window.sspFatigue.addTo(task); // fatigue.js: options.fatigue
    return task;
  }

  function onInput() {
    state.lastInputAt = performance.now();
    clearTimeout(state.timer);
    state.timer = setTimeout(update, DEBOUNCE_MS);
  }

  function headers() {
    const h = { "Content-Type": "application/json" };
    if (state.apiKey) h["X-API-Key"] = state.apiKey;
    return h;
  }

  async function post(path, body, signal) {
    const response = await fetch(path, {
      method: "POST", headers: headers(), body: JSON.stringify(body), signal,
    });
    const type = response.headers.get("content-type") || "";
    if (!response.ok) {
      let problem = { title: response.statusText, detail: "HTTP " + response.status, errors: [] };
      if (type.startsWith(PROBLEM) || type.startsWith("application/json")) problem = await response.json();
      problem.status = response.status;
      throw Object.assign(new Error(problem.detail || problem.title), { problem });
    }
    return type.startsWith("image/svg+xml") ? response.text() : response.json();
  }

  async function update() {
    if (state.controller) state.controller.abort(); // a newer input wins; the older answer is dropped
    const controller = new AbortController();
    state.controller = controller;
    const inputAt = state.lastInputAt;
    const task = currentTask();
    try {
      // one analysis answers everything shown: its JSON and its figure
      const answer = await post(state.spec.view, task, controller.signal);
      if (controller.signal.aborted) return;
      showProblem(null);
      showFigure(answer.svg);
      state.last = answer.analysis;
      showAnswer(answer.analysis);
      document.dispatchEvent(new CustomEvent("ssp:analysis", { detail: answer.analysis })); // fatigue.js
      const record = window.sspUi;
      record.updates += 1;
      if (inputAt !== null) {
        record.lastLatencyMs = performance.now() - inputAt;
        record.latenciesMs.push(record.lastLatencyMs);
      }
      $("figure").dataset.updates = String(record.updates);
    } catch (err) {
      if (err.name === "AbortError" || controller.signal.aborted) {
        window.sspUi.cancelled += 1;
        return;
      }
      showProblem(err.problem || { title: "The service did not answer", detail: String(err), errors: [] });
    }
  }

  function showFigure(svgText) {
    const doc = new DOMParser().parseFromString(svgText, "image/svg+xml");
    const svg = doc.documentElement;
    if (svg.nodeName !== "svg") return;
    $("figure-svg").replaceChildren(document.importNode(svg, true));
  }

  function setVerdict(node, code) {
    node.textContent = code ? words(code) : "";
    node.className = "verdict" + (code ? " level-" + (LEVEL[code] || "unknown") : "");
  }

  function force(n) { return Math.round(toShown("N", n)) + " " + shownUnit("N"); }

  function showAnswer(a) {
    const l5 = a.low_back.l5s1;
    const l4 = a.low_back.l4l5;
    $("l5s1-value").textContent = force(l5.compression_n);
    setVerdict($("l5s1-verdict"), l5.verdict);
    $("l4l5-value").textContent = force(l4.min_intensity.compression_n);
    setVerdict($("l4l5-verdict"), l4.verdict);
    setVerdict($("balance-status"), a.balance.status);
    const margin = english("m") ? tidy(Math.round(toShown("m", a.balance.margin_m) * 10) / 10) + " in"
      : Math.round(a.balance.margin_m * 1000) + " mm";
    $("balance-margin").textContent = "margin " + margin;
    const summary = a.summary;
    $("summary-box").hidden = !summary;
    if (summary) {
      setVerdict($("summary-status"), summary.status);
      $("weakest-joint").textContent = summary.weakest_joint
        ? "weakest: " + words(summary.weakest_joint) +
          (summary.weakest_percent_capable != null ? " (" + summary.weakest_percent_capable.toFixed(1) + " % capable)" : "")
        : "";
    }
    showWarnings(a.warnings || []);
    showStrength(a.strength || {});
    state.analysed = true;
    markStale(false);
  }

  function showWarnings(warnings) {
    const list = $("warnings");
    list.replaceChildren(...warnings.map((w) => el("li", { "data-code": w.code, text: w.message })));
    $("warnings-section").hidden = warnings.length === 0;
  }

  function showStrength(entries) {
    const rows = Object.entries(entries).map(([name, e]) => {
      const demand = Math.abs(e.demand_nm);
      const capable = e.percent_capable;
      const verdict = el("td", {});
      setVerdict(verdict, e.verdict);
      return el("tr", { "data-entry": name }, [
        el("th", { scope: "row", text: words(name) }),
        el("td", { text: words(e.direction) }),
        el("td", { class: "num", text: String(Math.round(toShown("N·m", demand))) }),
        el("td", { class: "num", text: capable == null ? "no table" : capable.toFixed(1) }),
        verdict,
      ]);
    });
    $("strength-table").tBodies[0].replaceChildren(...rows);
    $("strength-demand-head").textContent = "demand (" + shownUnit("N·m") + ")";
    $("strength-section").hidden = rows.length === 0;
  }

  function markStale(stale) {
    ["numbers", "warnings-section", "strength-section"].forEach((id) => $(id).classList.toggle("stale", stale));
    $("figure").classList.toggle("stale", stale);
    $("stale-note").hidden = !(stale && state.analysed);
  }

  function humanProblem(problem) {
    const n = (problem.errors || []).length;
    const type = String(problem.type || "");
    if (problem.status === 401) return "This service needs an API key: enter it under API key.";
    if (type.endsWith(":validation-error")) {
      return "Not analysed: " + (n === 1 ? "one value needs" : n + " values need") +
        " changing (marked beside " + (n === 1 ? "its field" : "their fields") + ")." +
        (state.units === "english" ? " The service states its ranges in SI units." : "");
    }
    if (type.endsWith(":invalid-task")) {
      return "This task cannot be analysed: " + (n ? problem.errors[0].message : problem.detail || "");
    }
    return (problem.title || "Not analysed") + (problem.detail ? ": " + problem.detail : "");
  }

  // A problem of an extra (the maximum load, an uploaded motion) in its own result line:
  // it says nothing of the form's values, so the numbers are not marked out of date.
  function extraProblemText(problem) {
    const errors = (problem.errors || []).slice(0, 4).map((e) =>
      (e.pointer || e.parameter || "the request") + ": " + e.message +
      (e.accepted ? " (accepted: " + e.accepted + ")" : ""));
    return [(problem.title || "Failed") + (problem.detail ? ": " + problem.detail : "")]
      .concat(errors).join(" · ");
  }

  function showExtraProblem(out, problem) {
    if (problem.status === 401) { showProblem(problem); return; }  // the page's key
    out.textContent = "Not done: " + extraProblemText(problem);
  }

  function showProblem(problem) {
    document.querySelectorAll(".field-error").forEach((node) => { node.textContent = ""; });
    document.querySelectorAll(".field.invalid").forEach((node) => node.classList.remove("invalid"));
    const banner = $("problem");
    if (!problem) { banner.hidden = true; banner.textContent = ""; return; }
    markStale(true);
    if (problem.status === 401) $("api-key-group").hidden = false;
    const unplaced = [];
    (problem.errors || []).forEach((e) => {
      const pointer = e.pointer || "";
      const id = idOf(pointer);
      const slot = $("err-" + id);
      const text = e.message + (e.accepted ? " (accepted: " + e.accepted + ")" : "");
      if (slot && !$("field-" + id).hidden) {
        slot.textContent = text;
        $("field-" + id).classList.add("invalid");
      } else if (!String(problem.type || "").endsWith(":invalid-task") || problem.errors.length > 1) {
        unplaced.push((state.labels[pointer] || pointer || e.parameter || "the request") + ": " + text);
      }
    });
    banner.textContent = [humanProblem(problem)].concat(unplaced).join(" · ");
    banner.hidden = false;
  }

  function setUpExtras(endpoints) {
    const extras = $("extras");
    if (endpoints.max_load) {
      extras.hidden = false;
      const button = $("max-load");
      button.hidden = false;
      button.disabled = false;
      button.addEventListener("click", async () => {
        const out = $("max-load-result");
        out.textContent = "searching…";
        try {
          const r = await post("v1/analyses:max-load", { task: currentTask() });
          const warned = ((r.analysis && r.analysis.warnings) || []).map((w) => words(w.code));
          out.textContent = "maximum total hand load " + force(r.max_total_n) +
            (r.binding ? " (bound by " + words(r.binding) + ")" : "") +
            (warned.length ? "; warnings there: " + [...new Set(warned)].join(", ") : "");
        } catch (err) {
          showExtraProblem(out, err.problem || { title: String(err), errors: [] });
        }
      });
    }
    if (endpoints.motions) {
      extras.hidden = false;
      const input = $("motion-upload");
      input.hidden = false;
      input.disabled = false;
      $("motion-upload-label").hidden = false;
      input.addEventListener("change", async () => {
        const file = input.files[0];
        if (!file) return;
        try {
          const motion = JSON.parse(await file.text());
          const r = await post("v1/motions", motion);
          const p = r.dynamic && r.dynamic.peaks && r.dynamic.peaks.l5s1_compression_n;
          $("motion-section").hidden = false;
          $("motion-result").textContent = r.frames + " frames" +
            (p ? "; dynamic L5/S1 peak " + force(p.value) + " at " + p.time_s.toFixed(2) + " s" : "") +
            ((r.gaps_filled || []).length ? "; " + r.gaps_filled.length + " landmark gaps filled" : "");
          if (endpoints.motion_figure) {
            const svg = await post("v1/figures/motion", motion);
            const doc = new DOMParser().parseFromString(svg, "image/svg+xml");
            if (doc.documentElement.nodeName === "svg") {
              $("motion-figure").replaceChildren(document.importNode(doc.documentElement, true));
            }
          }
        } catch (err) {
          $("motion-section").hidden = false;
          $("motion-figure").replaceChildren();
          showExtraProblem($("motion-result"), err.problem ||
            { title: "The motion file could not be read", detail: String(err), errors: [] });
        }
      });
    }
  }

  async function start() {
    const response = await fetch("ui/form.json");
    state.spec = await response.json();
    buildForm(state.spec);
    await update();
  }

  start().catch((err) => showProblem({ title: "The page could not start", detail: String(err), errors: [] }));
})();
