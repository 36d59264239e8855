
(function () {
  var uid = "__UID__", root = document.getElementById(uid);
  var P = window.Plotly;
  if (!P) { root.textContent = "plotly.js is not loaded: no linked view."; return; }
  var payload = JSON.parse(document.getElementById(uid + "-data").textContent);
  var S = payload.store;
  var sc = document.getElementById(uid + "-scatter");
  var rs = document.getElementById(uid + "-response");
  var A = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_", D = {};
  for (var a = 0; a < 64; a++) D[A.charCodeAt(a)] = a;
  function decode(s, lim) {
    var n = s.length / 2, out = new Array(n), span = lim[1] > lim[0] ? lim[1] - lim[0] : 1;
    for (var k = 0; k < n; k++)
      out[k] = lim[0] + (D[s.charCodeAt(2 * k)] * 64 + D[s.charCodeAt(2 * k + 1)]) / 4095 * span;
    return out;
  }
  function fmt(names, v) {
    return names.map(function (n, j) { return n + "=" + Number(v[j].toPrecision(4)); }).join(", ");
  }
  function col(M, j) { return M.map(function (r) { return r[j]; }); }
  var state = {selected: null, space: S.space};
  function point(i) {
    var M = state.space === "front" ? S.F : S.X;
    return [[M[i][0]], [M[i][1]], [M[i][2]]];
  }
  function commit(i) {
    state.selected = i;
    var t = S.t.slice(), y = decode(S.y[i], S.ylim[i]), u = decode(S.u[i], S.ulim[i]);
    var pk = S.peak[i], j = 0;
    while (j < t.length && t[j] < pk[0]) j++;
    var ty = t.slice(); ty.splice(j, 0, pk[0]); y.splice(j, 0, pk[1]);
    P.update(rs, {x: [ty, [ty[0], ty[ty.length - 1]], t], y: [y, [1, 1], u]},
             {"title.text": fmt(S.variable_names, S.X[i]) + "<br>" +
                            fmt(S.objective_names, S.F[i])},
             [0, 1, 2]);
    var p = point(i);
    P.restyle(sc, {x: [p[0]], y: [p[1]], z: [p[2]]}, [1]);
    root.dataset.selected = String(i);
    root.dispatchEvent(new CustomEvent("scmpaper:select", {detail: i}));
  }
  function setSpace(space) {
    state.space = space;
    var M = space === "front" ? S.F : S.X, L = S.labels[space];
    P.update(sc, {x: [col(M, 0)], y: [col(M, 1)], z: [col(M, 2)]},
             {"scene.xaxis.title.text": L[0], "scene.yaxis.title.text": L[1],
              "scene.zaxis.title.text": L[2], "title.text": S.space_titles[space]}, [0]);
    if (state.selected !== null) {
      var p = point(state.selected);
      P.restyle(sc, {x: [p[0]], y: [p[1]], z: [p[2]]}, [1]);
    }
    root.dataset.space = space;
  }
  var spaces = ["front", "set"];
  payload.scatter.layout.updatemenus = [{type: "buttons", direction: "right", x: 0, y: 1.0,
    xanchor: "left", yanchor: "bottom", active: spaces.indexOf(S.space), showactive: true,
    buttons: spaces.map(function (s) {
      return {label: s === "front" ? "Pareto front" : "Pareto set", method: "skip", args: [s]};
    })}];
  var down = null, pending = null, lastDrag = -1e9;
  // commit after plotly's own mouse-up handling, not inside it (its redraw would re-emit)
  function later(i) { setTimeout(function () { if (i !== state.selected) commit(i); }, 0); }
  Promise.all([
    P.newPlot(sc, payload.scatter.data, payload.scatter.layout, {responsive: false}),
    P.newPlot(rs, payload.response.data, payload.response.layout, {responsive: false})
  ]).then(function () {
    sc.addEventListener("pointerdown", function (e) {
      down = {x: e.clientX, y: e.clientY}; pending = null;
    }, true);
    window.addEventListener("pointerup", function (e) {
      if (!down) return;
      var moved = Math.hypot(e.clientX - down.x, e.clientY - down.y) > 5;
      down = null;
      if (moved) { pending = null; lastDrag = Date.now(); }
      else if (pending !== null) { var i = pending; pending = null; later(i); }
    }, true);
    sc.on("plotly_click", function (ev) {
      var pts = (ev && ev.points || []).filter(function (q) { return q.curveNumber === 0; });
      if (!pts.length) return;
      var i = pts[0].pointNumber;
      // plotly re-emits the click when a redraw happens with the button still down: a
      // click on the shown design changes nothing (this also ends that feedback loop)
      if (i === state.selected) return;
      if (down) pending = i;                       // decide on pointer-up
      else if (Date.now() - lastDrag > 150) later(i);  // click reported after a quick release
    });
    sc.on("plotly_buttonclicked", function (ev) { setSpace(ev.button.args[0]); });
    root.scmpaper = {select: commit, setSpace: setSpace, state: state, store: S};
    root.dataset.ready = "1";
    if (S.selected !== null) commit(S.selected);
  });
})();
