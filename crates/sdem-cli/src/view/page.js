// sdem view: the interactive page. Reads the model sdem exported (the JSON in
// #sdem-model), recomputes forward kinematics when a slider moves, draws the robot
// on the canvas (drag to rotate), and evaluates the gravity and mass-matrix
// programs sdem generated at the sliders' configuration.
(function () {
  "use strict";
  var model = JSON.parse(document.getElementById("sdem-model").textContent);
  var dof = model.coordinates.length;
  var q = model.q.slice();

  // 4x4 transforms, row-major arrays of 16.
  function mul(a, b) {
    var c = new Array(16);
    for (var i = 0; i < 4; i++) {
      for (var k = 0; k < 4; k++) {
        var s = 0;
        for (var m = 0; m < 4; m++) s += a[4 * i + m] * b[4 * m + k];
        c[4 * i + k] = s;
      }
    }
    return c;
  }
  function motion(joint, x) {
    var a = joint.axis;
    if (joint.type === "prismatic") {
      return [1, 0, 0, a[0] * x, 0, 1, 0, a[1] * x, 0, 0, 1, a[2] * x, 0, 0, 0, 1];
    }
    var c = Math.cos(x), s = Math.sin(x), v = 1 - c;
    return [
      c + a[0] * a[0] * v, a[0] * a[1] * v - a[2] * s, a[0] * a[2] * v + a[1] * s, 0,
      a[1] * a[0] * v + a[2] * s, c + a[1] * a[1] * v, a[1] * a[2] * v - a[0] * s, 0,
      a[2] * a[0] * v - a[1] * s, a[2] * a[1] * v + a[0] * s, c + a[2] * a[2] * v, 0,
      0, 0, 0, 1
    ];
  }
  function apply(t, p) {
    return [
      t[0] * p[0] + t[1] * p[1] + t[2] * p[2] + t[3],
      t[4] * p[0] + t[5] * p[1] + t[6] * p[2] + t[7],
      t[8] * p[0] + t[9] * p[1] + t[10] * p[2] + t[11]
    ];
  }
  function rotate(t, v) {
    return [
      t[0] * v[0] + t[1] * v[1] + t[2] * v[2],
      t[4] * v[0] + t[5] * v[1] + t[6] * v[2],
      t[8] * v[0] + t[9] * v[1] + t[10] * v[2]
    ];
  }
  var IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];

  // Forward kinematics: the world pose of every body, joint frame and named frame.
  function kinematics(q) {
    var body = [IDENTITY];
    var joint = [];
    model.joints.forEach(function (j) {
      var x = j.offset + (j.column >= 0 ? j.gain * q[j.column] : 0);
      var at = mul(body[j.parent], j.origin);
      joint.push(at);
      body[j.child] = mul(mul(at, motion(j, x)), j.post);
    });
    var frame = model.frames.map(function (f) { return mul(body[f.body], f.transform); });
    return { body: body, joint: joint, frame: frame };
  }

  // The programs sdem generated, run as written: each entry of code is one operation
  // on earlier entries.
  function run(program, q) {
    var code = program.code, v = new Float64Array(code.length);
    for (var i = 0; i < code.length; i++) {
      var c = code[i];
      switch (c[0]) {
        case "c": v[i] = c[1]; break;
        case "q": v[i] = q[c[1]]; break;
        case "cos": v[i] = Math.cos(v[c[1]]); break;
        case "sin": v[i] = Math.sin(v[c[1]]); break;
        case "sqrt": v[i] = Math.sqrt(v[c[1]]); break;
        case "sign": v[i] = v[c[1]] > 0 ? 1 : v[c[1]] < 0 ? -1 : 0; break;
        case "neg": v[i] = -v[c[1]]; break;
        case "add": v[i] = v[c[1]] + v[c[2]]; break;
        case "sub": v[i] = v[c[1]] - v[c[2]]; break;
        case "mul": v[i] = v[c[1]] * v[c[2]]; break;
        case "div": v[i] = v[c[1]] / v[c[2]]; break;
        default: throw new Error("unknown operation " + c[0]);
      }
    }
    return program.output.map(function (h) { return v[h]; });
  }

  // Eigenvalues of a symmetric n x n matrix (row-major) by cyclic Jacobi rotations.
  function eigenvalues(m, n) {
    var a = m.slice();
    for (var sweep = 0; sweep < 100; sweep++) {
      var off = 0, diag = 0;
      for (var i = 0; i < n; i++) {
        diag += a[i * n + i] * a[i * n + i];
        for (var k = i + 1; k < n; k++) off += a[i * n + k] * a[i * n + k];
      }
      if (off <= 1e-32 * diag) break;
      for (var p = 0; p < n; p++) {
        for (var r = p + 1; r < n; r++) {
          var apr = a[p * n + r];
          if (apr === 0) continue;
          var theta = (a[r * n + r] - a[p * n + p]) / (2 * apr);
          var t = (theta >= 0 ? 1 : -1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
          var c = 1 / Math.sqrt(t * t + 1), s = t * c;
          for (var k2 = 0; k2 < n; k2++) {
            var akp = a[k2 * n + p], akr = a[k2 * n + r];
            a[k2 * n + p] = c * akp - s * akr;
            a[k2 * n + r] = s * akp + c * akr;
          }
          for (var k3 = 0; k3 < n; k3++) {
            var apk = a[p * n + k3], ark = a[r * n + k3];
            a[p * n + k3] = c * apk - s * ark;
            a[r * n + k3] = s * apk + c * ark;
          }
        }
      }
    }
    var e = [];
    for (var d = 0; d < n; d++) e.push(a[d * n + d]);
    return e;
  }
  function condition(m, n) {
    if (n === 0) return 1;
    var e = eigenvalues(m, n).map(Math.abs);
    return Math.max.apply(null, e) / Math.min.apply(null, e);
  }

  // The camera: yaw about world z, pitch above the horizon; drag to change them.
  var camera = { yaw: -Math.PI / 4, pitch: Math.asin(1 / Math.sqrt(3)) };
  function axes() {
    var cp = Math.cos(camera.pitch), sp = Math.sin(camera.pitch);
    var cy = Math.cos(camera.yaw), sy = Math.sin(camera.yaw);
    var toward = [cp * cy, cp * sy, sp];
    var up = [-sp * cy, -sp * sy, cp];
    var right = [up[1] * toward[2] - up[2] * toward[1], up[2] * toward[0] - up[0] * toward[2],
      up[0] * toward[1] - up[1] * toward[0]];
    return { right: right, up: up, toward: toward };
  }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function add(a, b, k) { return [a[0] + k * b[0], a[1] + k * b[1], a[2] + k * b[2]]; }
  function origin(t) { return [t[3], t[7], t[11]]; }

  // Scale and centre from the exported configuration, kept while sliders move.
  var home = kinematics(q);
  var points = [origin(IDENTITY)];
  home.joint.forEach(function (t) { points.push(origin(t)); });
  home.body.forEach(function (t) { points.push(origin(t)); });
  home.frame.forEach(function (t) { points.push(origin(t)); });
  var centre = [0, 1, 2].map(function (i) {
    var lo = Infinity, hi = -Infinity;
    points.forEach(function (p) { lo = Math.min(lo, p[i]); hi = Math.max(hi, p[i]); });
    return (lo + hi) / 2;
  });
  var radius = 0;
  points.forEach(function (p) { radius = Math.max(radius, Math.hypot(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2])); });
  radius = Math.max(radius, 0.05);
  var glyph = 0.16 * radius;
  var heaviest = model.bodies.reduce(function (m, b) { return Math.max(m, b.mass); }, 0);

  var canvas = document.getElementById("sdem-canvas");
  var ctx = canvas.getContext("2d");
  var drawn = null;

  function draw(k) {
    var v = axes();
    var scale = 0.45 * Math.min(canvas.width, canvas.height) / radius;
    function at(p) {
      var d = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
      return [canvas.width / 2 + scale * dot(d, v.right), canvas.height / 2 - scale * dot(d, v.up)];
    }
    function line(a, b, colour, width, dash) {
      var pa = at(a), pb = at(b);
      ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.setLineDash(dash || []);
      ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
    }
    ctx.setLineDash([]);
    ctx.fillStyle = "#fafafa"; ctx.fillRect(0, 0, canvas.width, canvas.height);
    // World axes at the origin, faint.
    [[1, 0, 0, "#e8b4b4"], [0, 1, 0, "#b4dcb4"], [0, 0, 1, "#b4c8e8"]].forEach(function (a) {
      line([0, 0, 0], [a[0] * glyph * 2, a[1] * glyph * 2, a[2] * glyph * 2], a[3], 1);
    });
    // Links: from where each body is driven, through its frame's origin, to each
    // child joint and frame it carries.
    var starts = [origin(k.body[0])];
    model.joints.forEach(function (j, i) { starts[j.child] = origin(k.joint[i]); });
    function link(b, end) {
      var path = [starts[b], origin(k.body[b]), end].map(at);
      ctx.strokeStyle = "#333"; ctx.lineWidth = 4; ctx.setLineDash([]); ctx.lineJoin = "round"; ctx.lineCap = "round";
      ctx.beginPath(); ctx.moveTo(path[0][0], path[0][1]);
      ctx.lineTo(path[1][0], path[1][1]); ctx.lineTo(path[2][0], path[2][1]); ctx.stroke();
    }
    model.joints.forEach(function (j, i) { link(j.parent, origin(k.joint[i])); });
    model.frames.forEach(function (f, i) { link(f.body, origin(k.frame[i])); });
    model.loops.forEach(function (l) {
      line(origin(k.frame[l.a]), origin(k.frame[l.b]), "#9467bd", 2, [6, 4]);
    });
    model.bodies.forEach(function (b, i) {
      if (!(b.mass > 0)) return;
      var c = at(apply(k.body[i], b.com));
      ctx.fillStyle = "rgba(43,138,62,0.8)";
      ctx.beginPath(); ctx.arc(c[0], c[1], 9 * Math.sqrt(b.mass / heaviest), 0, 2 * Math.PI); ctx.fill();
    });
    ctx.font = "12px sans-serif";
    model.joints.forEach(function (j, i) {
      var o = origin(k.joint[i]);
      var axis = rotate(k.joint[i], j.axis);
      var tip = add(o, axis, glyph);
      line(o, tip, "#e07b00", 2);
      var po = at(o), pt = at(tip);
      var dx = pt[0] - po[0], dy = pt[1] - po[1], len = Math.hypot(dx, dy);
      if (len > 1) {
        var ux = dx / len, uy = dy / len;
        ctx.fillStyle = "#e07b00"; ctx.beginPath(); ctx.moveTo(pt[0], pt[1]);
        ctx.lineTo(pt[0] - 7 * ux - 3.5 * uy, pt[1] - 7 * uy + 3.5 * ux);
        ctx.lineTo(pt[0] - 7 * ux + 3.5 * uy, pt[1] - 7 * uy - 3.5 * ux); ctx.fill();
      } else { ux = 1; uy = 0; }
      if (j.type === "revolute") {
        ctx.strokeStyle = "#e07b00"; ctx.fillStyle = "#fff"; ctx.lineWidth = 1.5;
        ctx.beginPath(); ctx.arc(po[0], po[1], 6, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
      } else {
        ctx.strokeStyle = "#1f77b4"; ctx.lineWidth = 2;
        [-3, 3].forEach(function (s) {
          var cx = po[0] + s * ux, cy = po[1] + s * uy;
          ctx.beginPath(); ctx.moveTo(cx - 7 * uy, cy + 7 * ux); ctx.lineTo(cx + 7 * uy, cy - 7 * ux); ctx.stroke();
        });
      }
      ctx.fillStyle = "#444"; ctx.fillText(j.name, po[0] + 8, po[1] - 8);
    });
    model.frames.forEach(function (f, i) {
      var t = k.frame[i], o = origin(t);
      ["#d62728", "#2ca02c", "#1f77b4"].forEach(function (colour, c) {
        line(o, add(o, [t[c], t[4 + c], t[8 + c]], 0.75 * glyph), colour, 2);
      });
      var p = at(o);
      ctx.fillStyle = "#1f4e79"; ctx.fillText(f.name, p[0] + 8, p[1] + 14);
    });
    drawn = { kinematics: k, at: at };
  }

  // The dynamics panel: g(q) and cond M(q) from sdem's programs at the sliders' q.
  function showDynamics() {
    var g = run(model.programs.gravity, q);
    var m = run(model.programs.massMatrix, q);
    var rows = document.getElementById("sdem-gravity").children;
    for (var i = 0; i < dof; i++) rows[i].lastChild.textContent = g[i].toFixed(4);
    document.getElementById("sdem-cond").textContent = condition(m, dof).toPrecision(6);
    return { gravity: g, cond: condition(m, dof) };
  }

  var current = null;
  function update() {
    draw(kinematics(q));
    current = showDynamics();
  }

  // One slider per independent coordinate; moving one is the only way q changes.
  var sliders = {};
  var panel = document.getElementById("sdem-sliders");
  var table = document.getElementById("sdem-gravity");
  model.coordinates.forEach(function (c, i) {
    var row = document.createElement("label");
    row.className = "slider";
    var name = document.createElement("span");
    name.textContent = c.name;
    var input = document.createElement("input");
    input.type = "range";
    input.min = String(c.lower);
    input.max = String(c.upper);
    input.step = "any";
    input.value = String(q[i]);
    input.setAttribute("data-joint", c.name);
    var shown = document.createElement("output");
    shown.textContent = q[i].toFixed(3) + (c.type === "prismatic" ? " m" : " rad");
    input.addEventListener("input", function () {
      q[i] = parseFloat(input.value);
      shown.textContent = q[i].toFixed(3) + (c.type === "prismatic" ? " m" : " rad");
      update();
    });
    row.appendChild(name); row.appendChild(input); row.appendChild(shown);
    panel.appendChild(row);
    sliders[c.name] = input;
    var tr = document.createElement("tr");
    var th = document.createElement("th"); th.textContent = c.name;
    var td = document.createElement("td");
    tr.appendChild(th); tr.appendChild(td); table.appendChild(tr);
  });

  var dragging = null;
  canvas.addEventListener("pointerdown", function (e) {
    dragging = [e.clientX, e.clientY];
    // A synthetic event's pointer cannot be captured; dragging works without it.
    try { canvas.setPointerCapture(e.pointerId); } catch (err) { /* not an active pointer */ }
  });
  canvas.addEventListener("pointerup", function () { dragging = null; });
  canvas.addEventListener("pointermove", function (e) {
    if (!dragging) return;
    camera.yaw -= 0.01 * (e.clientX - dragging[0]);
    camera.pitch = Math.max(-1.55, Math.min(1.55, camera.pitch + 0.01 * (e.clientY - dragging[1])));
    dragging = [e.clientX, e.clientY];
    draw(kinematics(q));
  });

  function frameIndex(name) {
    for (var i = 0; i < model.frames.length; i++) if (model.frames[i].name === name) return i;
    throw new Error("no frame named " + name);
  }

  // The hook tests (and curious users) drive the page through.
  window.sdemView = {
    joints: function () { return model.coordinates.map(function (c) { return c.name; }); },
    frames: function () { return model.frames.map(function (f) { return f.name; }); },
    // Moves a slider as a user would: sets its value and dispatches an input event.
    setJoint: function (name, value) {
      var s = sliders[name];
      if (!s) throw new Error("no joint slider named " + name);
      s.value = String(value);
      s.dispatchEvent(new Event("input", { bubbles: true }));
      return parseFloat(s.value);
    },
    configuration: function () { return q.slice(); },
    // The world position of a frame's origin as last drawn.
    endEffector: function (name) { return origin(drawn.kinematics.frame[frameIndex(name)]); },
    // The frame's world rotation as last drawn, row-major 3 x 3.
    frameRotation: function (name) {
      var t = drawn.kinematics.frame[frameIndex(name)];
      return [t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10]];
    },
    // Where that origin was drawn on the canvas, pixels.
    screenPosition: function (name) { return drawn.at(origin(drawn.kinematics.frame[frameIndex(name)])); },
    gravity: function () { return current.gravity.slice(); },
    conditionNumber: function () { return current.cond; },
    rotate: function (yaw, pitch) { camera.yaw = yaw; camera.pitch = pitch; draw(kinematics(q)); },
    camera: function () { return [camera.yaw, camera.pitch]; },
    // Drags the mouse across the canvas by (dx, dy) pixels, as a user does.
    drag: function (dx, dy) {
      var r = canvas.getBoundingClientRect(), x = r.left + 20, y = r.top + 20;
      function send(type, px, py) {
        canvas.dispatchEvent(new PointerEvent(type, { clientX: px, clientY: py, pointerId: 1, bubbles: true }));
      }
      send("pointerdown", x, y);
      send("pointermove", x + dx, y + dy);
      send("pointerup", x + dx, y + dy);
    }
  };

  update();

  // The page's arithmetic against sdem's at the exported configuration.
  (function () {
    var g = run(model.programs.gravity, model.q);
    var worst = 0;
    for (var i = 0; i < dof; i++) {
      worst = Math.max(worst, Math.abs(g[i] - model.exported.gravity[i]) / Math.max(1, Math.abs(model.exported.gravity[i])));
    }
    var m = run(model.programs.massMatrix, model.q);
    var cond = condition(m, dof);
    worst = Math.max(worst, Math.abs(cond - model.exported.cond) / model.exported.cond);
    document.getElementById("sdem-check").textContent =
      "At the exported configuration, sdem computed cond M = " + model.exported.cond.toPrecision(6) +
      "; this page agrees to a relative " + worst.toExponential(1) + ".";
  })();

  // #test=joint:value,... moves the sliders through the hook and writes what was
  // drawn into #sdem-test-result (optional &frame=NAME; default the last frame).
  var hash = window.location.hash.replace(/^#/, "");
  if (hash.indexOf("test=") === 0 || hash.indexOf("&test=") >= 0) {
    var out = document.getElementById("sdem-test-result");
    try {
      var params = {};
      hash.split("&").forEach(function (kv) {
        var at = kv.indexOf("=");
        if (at > 0) params[kv.slice(0, at)] = decodeURIComponent(kv.slice(at + 1));
      });
      (params.test || "").split(",").filter(Boolean).forEach(function (pair) {
        var parts = pair.split(":");
        if (parts.length !== 2 || !isFinite(Number(parts[1]))) throw new Error("bad test entry " + pair);
        window.sdemView.setJoint(parts[0], Number(parts[1]));
      });
      var frame = params.frame || model.frames[model.frames.length - 1].name;
      var hook = window.sdemView;
      var lines = [
        "status ok",
        "q " + hook.configuration().join(" "),
        "frame " + frame,
        "position " + hook.endEffector(frame).join(" "),
        "screen " + hook.screenPosition(frame).join(" "),
        "gravity " + hook.gravity().join(" "),
        "cond " + hook.conditionNumber()
      ];
      hook.frames().forEach(function (name) {
        lines.push("at:" + name + " " + hook.endEffector(name).join(" "));
        lines.push("rotation:" + name + " " + hook.frameRotation(name).join(" "));
      });
      if (params.drag) {
        var d = params.drag.split(",").map(Number);
        hook.drag(d[0], d[1]);
        lines.push("camera " + hook.camera().join(" "));
        lines.push("dragged-position " + hook.endEffector(frame).join(" "));
        lines.push("dragged-screen " + hook.screenPosition(frame).join(" "));
      }
      out.textContent = lines.join("\n");
    } catch (e) {
      out.textContent = "status error " + e.message;
    }
  }
})();
