// The page's "predict a lift" panel: POST v1/motions:predict from the page's posture (or a
// grip target) at the start and the end, the load, the box and the duration; the motion's
// figure from v1/figures/motion, the prediction's numbers, and the motion to download.
// Independent of ui.js: it reads the page's posture fields by their JSON pointers.
"use strict";

(function () {
  const $ = (id) => document.getElementById(id);
  const rad = (d) => (d * Math.PI) / 180;
  const deg = (r) => (r * 180) / Math.PI;
  const ends = { start: null, end: null }; // captured postures
  let motionUrl = null;

  function field(pointer) {
    const input = document.querySelector(`input[type=number][data-pointer="${pointer}"]`);
    return input && input.value.trim() !== "" ? Number(input.value) : NaN;
  }

  // a segment of the right arm put into the sagittal plane (docs/model.md §18.1)
  function sagittal(prefix) {
    const e = rad(field(prefix + "/vertical_deg"));
    const a = rad(field(prefix + "/horizontal_deg"));
    const theta = Math.atan2(Math.sin(e), Math.cos(e) * Math.sin(a));
    return {
      vertical_deg: deg(Math.atan2(Math.sin(theta), Math.abs(Math.cos(theta)))),
      horizontal_deg: Math.cos(theta) >= 0 ? 90 : -90,
    };
  }

  // the page's current posture as a sagittal, symmetric one (the right side for both)
  function pagePosture() {
    const side = {
      upper_arm: sagittal("/posture/right/upper_arm"),
      forearm: sagittal("/posture/right/forearm"),
      upper_leg_deg: field("/posture/right/upper_leg_deg"),
      lower_leg_deg: field("/posture/right/lower_leg_deg"),
    };
    return {
      trunk: { flexion_deg: field("/posture/trunk/flexion_deg"), lateral_bend_deg: 0, axial_rotation_deg: 0 },
      right: side,
      left: JSON.parse(JSON.stringify(side)),
    };
  }

  function boundary(which) {
    if ($(`predict-${which}-kind`).value === "grip") {
      return { grip_m: [Number($(`predict-${which}-y`).value), Number($(`predict-${which}-z`).value)] };
    }
    return { posture: ends[which] || pagePosture() };
  }

  function headers() {
    const h = { "Content-Type": "application/json" };
    const key = $("api-key");
    if (key && key.value) h["X-API-Key"] = key.value;
    return h;
  }

  async function post(path, body) {
    const r = await fetch(path, { method: "POST", headers: headers(), body: JSON.stringify(body) });
    const type = r.headers.get("content-type") || "";
    if (!r.ok) {
      const p = type.includes("json") ? await r.json() : { title: r.statusText, errors: [] };
      const where = (p.errors || []).map((e) => e.pointer + ": " + e.message).join("; ");
      throw new Error((p.detail || p.title || "HTTP " + r.status) + (where ? " (" + where + ")" : ""));
    }
    return type.startsWith("image/svg+xml") ? r.text() : r.json();
  }

  function capture(which) {
    ends[which] = pagePosture();
    $(`predict-${which}-kind`).value = "posture";
    $(`predict-${which}-note`).textContent = "trunk " + ends[which].trunk.flexion_deg + "°, legs " +
      ends[which].right.upper_leg_deg + "/" + ends[which].right.lower_leg_deg + "°";
  }

  function show(answer) {
    const p = answer.prediction;
    const peak = (j) => p.peak_demand_nm[j].value_nm.toFixed(0) + " N·m";
    const lines = [
      "solver: " + p.solver.status + " (" + p.solver.chosen.replace(/_/g, " ") + ")",
      "J = " + p.objective.toFixed(3) + " s (baseline " + p.baseline_objective.toFixed(3) + ")",
      "L5/S1 peak " + p.peak_l5s1_compression_n.static.toFixed(0) + " N static, " +
        p.peak_l5s1_compression_n.dynamic.toFixed(0) + " N dynamic",
      "peak demands: hip " + peak("hip") + ", knee " + peak("knee") + ", ankle " + peak("ankle") +
        ", shoulder " + peak("shoulder") + ", elbow " + peak("elbow"),
      "grip path " + p.load_travel_m.toFixed(2) + " m, work " + p.work_j.toFixed(0) + " J",
    ].concat(answer.warnings.map((w) => "warning: " + w.code.replace(/_/g, " ")));
    $("predict-result").textContent = lines.join("\n");
    if (motionUrl) URL.revokeObjectURL(motionUrl);
    motionUrl = URL.createObjectURL(new Blob([JSON.stringify(answer.motion)], { type: "application/json" }));
    const link = $("predict-download");
    link.href = motionUrl;
    link.hidden = false;
  }

  async function predict() {
    const button = $("predict-run");
    button.disabled = true;
    $("predict").dataset.state = "busy";
    $("predict-result").textContent = "predicting…";
    try {
      const sex = document.querySelector("input[name=sex]:checked");
      const body = {
        subject: { sex: sex ? sex.value : "male", percentile: field("/subject/percentile") || 50 },
        lift: {
          duration_s: Number($("predict-duration").value),
          start: boundary("start"),
          end: boundary("end"),
          load: {
            mass_kg: Number($("predict-mass").value),
            box: { depth_m: Number($("predict-box-depth").value), height_m: Number($("predict-box-height").value) },
          },
        },
      };
      const answer = await post("v1/motions:predict", body);
      show(answer);
      // the motion's figure in the wide results column, where it can be read
      $("predict-figure").innerHTML = await post("v1/figures/motion", answer.motion);
      $("predict-section").hidden = false;
      $("predict-section").scrollIntoView({ block: "nearest" });
      $("predict").dataset.state = "done";
    } catch (err) {
      $("predict-result").textContent = String(err.message || err);
      $("predict").dataset.state = "failed";
    } finally {
      button.disabled = false;
    }
  }

  function start() {
    if (!$("predict")) return;
    $("predict-start-capture").addEventListener("click", () => capture("start"));
    $("predict-end-capture").addEventListener("click", () => capture("end"));
    $("predict-run").addEventListener("click", predict);
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
