  // Inlined into dashboard.html's script at its @include line (cmake/AssembleDashboard.cmake),
  // inside the page's one function, so it shares its helpers ($, api, el, …).
  // ---- what this token may do (issue 25 item 3): controls only for a token that may use them
  function loadWho() {
    return api("/whoami").then(function (r) {
      scope = r.body && r.body.ok ? r.body.scope : null;
      updateControls();
    });
  }
  var LIVE = ["running", "waiting", "paused", "suspended", "created"];
  function updateControls() {
    var mayControl = (scope === "control" || scope === "admin") && !readOnly && !!chosen;
    var live = LIVE.indexOf(sessionState) >= 0;
    $("controls").hidden = !(mayControl && live);
    var paused = sessionState === "paused";
    $("pause").hidden = paused; $("pause-now").hidden = paused; $("resume").hidden = !paused;
    $("issue-box").hidden = !(scope === "issue" && sessionState === "finished");
    $("amend-toggle").hidden = !currentCert;
    $("issue").hidden = !!currentCert;
  }
  // A refusal in the server's own words, shown where the operator is looking: the message is a
  // live region (role=alert) and is scrolled into view, so a phone shows it too (issue 25).
  function answer(out, r, okText) {
    if (r.body && r.body.ok) {
      out.dataset.outcome = "ok";
      out.textContent = okText;
    } else {
      var err = r.body && r.body.error ? r.body.error : null;
      out.dataset.outcome = r.status ? "refused" : "error";
      out.textContent = r.status
        ? (lang === "zh" ? "被拒绝（" : "Refused (") + r.status + (err && err.code ? " " + err.code : "") +
          (lang === "zh" ? "）：" : "): ") + (err && err.message ? err.message : (r.text || "no message"))
        : (lang === "zh" ? "无法连接守护进程：" : "Could not reach the daemon: ") + (r.error || "network error");
    }
    out.scrollIntoView({ block: "nearest" });
    return !!(r.body && r.body.ok);
  }
  function post(path, body) {
    return api("/sessions/" + encodeURIComponent(chosen) + path, {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body || {}) });
  }
  function control(path, body, okText) {
    var out = $("control-result");
    post(path, body).then(function (r) { answer(out, r, okText); pollStatus(); });
  }
  $("pause").addEventListener("click", function () {
    control("/pause", {}, lang === "zh" ? "将在本组结束时暂停。" : "Pausing at the end of this run.");
  });
  $("pause-now").addEventListener("click", function () {
    control("/pause", { immediate: true }, lang === "zh" ? "已暂停；本组将重做。" : "Paused now; this run is redone.");
  });
  $("resume").addEventListener("click", function () {
    control("/resume", {}, lang === "zh" ? "已继续。" : "Resumed.");
  });
  $("abort").addEventListener("click", function () {
    $("abort-text").textContent = (lang === "zh" ? "中止校准 " : "Abort session ") + chosen +
      (lang === "zh" ? "？已记录的读数保留，但不会出证书。" : "? Its readings stay in the journal, but it gets no certificate.");
    $("abort-ask").hidden = false;
    $("abort-no").focus();
  });
  $("abort-no").addEventListener("click", function () { $("abort-ask").hidden = true; $("abort").focus(); });
  $("abort-yes").addEventListener("click", function () {
    $("abort-ask").hidden = true;
    control("/abort", {}, lang === "zh" ? "已中止。" : "Aborted.");
  });

  // ---- results (issue 25 item 1): exactly the result value's figures and statements --------
  function loadResults() {
    var g = generation, id = chosen;
    if (!id) return;
    api("/sessions/" + encodeURIComponent(id) + "/results").then(function (r) {
      if (g !== generation || !r.body || !r.body.ok) return;
      renderResults(r.body.results && r.body.results.items ? r.body.results : null);
    });
  }
  function shown(v) { return v === null || v === undefined ? "—" : String(v); }
  function renderResults(res) {
    lastResults = res;
    var tb = $("results-table").tBodies[0], pb = $("points-table").tBodies[0], fl = $("flags");
    var sb = $("supp-table").tBodies[0];
    tb.replaceChildren(); pb.replaceChildren(); fl.replaceChildren(); sb.replaceChildren();
    // Appendix B's items in their table; supplementary ones (issue 27: declared outside the
    // specification on every output) in their own, with a term the record did not resolve
    // shown as results.json states it ("not resolved"), not hidden.
    var all = res ? res.items || [] : [];
    var items = all.filter(function (i) { return i.value !== null && !i.supplementary; });
    var supp = all.filter(function (i) { return i.supplementary && (i.value !== null || i.resolved === false); });
    $("results-table").hidden = !items.length;
    $("supp").hidden = !supp.length;
    $("results-status").textContent = items.length || supp.length ? "" : tr("no_results");
    items.concat(supp).forEach(function (i) {
      var tr_ = el("tr");
      tr_.dataset.item = i.id;
      var name = el("td", "", i.id + " " + (lang === "zh" ? i.name_zh : i.name_en));
      name.title = (lang === "zh" ? i.name_en : i.name_zh) + " (" + i.clause + ")";
      tr_.appendChild(name);
      // Shown to the item's resolution, as the certificate prints it (data-value keeps the
      // result value's own number); a display, not a computation.
      var dp = i.resolution > 0 ? Math.max(0, Math.min(12, -Math.floor(Math.log10(i.resolution) + 1e-9))) : null;
      var v = el("td", "v", i.value === null ? "—" :
                 (dp === null ? shown(i.value) : Number(i.value).toFixed(dp)) + " " + i.unit);
      v.dataset.value = shown(i.value);
      tr_.appendChild(v);
      var u = el("td", "u", i.U === null || i.U === undefined ? "—" : shown(i.U) + " " + i.unit +
                 (i.k !== null && i.k !== undefined ? " (k = " + i.k + ")" : ""));
      u.dataset.u = shown(i.U);
      tr_.appendChild(u);
      tr_.appendChild(el("td", "st", lang === "zh" ? i.statement_zh : i.statement_en));
      (i.supplementary ? sb : tb).appendChild(tr_);
      (i.flags || []).forEach(function (f) { fl.appendChild(el("li", "", i.id + ": " + f)); });
    });
    var pts = res ? res.points || [] : [];
    $("points-table").hidden = !pts.length;
    pts.forEach(function (p) {
      var row = el("tr");
      row.appendChild(el("td", "", shown(p.point_deg)));
      row.appendChild(el("td", "e", shown(p.E_arcsec)));
      row.appendChild(el("td", "r", shown(p.R_arcsec)));
      pb.appendChild(row);
    });
    (res ? res.flags || [] : []).forEach(function (f) {
      fl.appendChild(el("li", "", f.message + " (" + f.code + ")"));
    });
  }

  // ---- the certificate (issue 25 item 2) -----------------------------------------------------
  function loadCertAgain() {
    var g = generation;
    api("/sessions/" + encodeURIComponent(chosen)).then(function (r) {
      if (g !== generation || !r.body || !r.body.ok) return;
      showCert(r.body.session.state, r.body.certificates || []);
    });
  }
  function showCert(state, certs) {
    var cur = certs.length ? certs[certs.length - 1] : null;
    currentCert = cur ? cur.number : null;
    var st = $("cert-status");
    if (cur) {
      st.textContent = (lang === "zh" ? "已签发，编号 " : "issued as ") + cur.number + " · " +
        cur.signatory + " · " + cur.issued_at + (cur.replaces ? " · " +
        (lang === "zh" ? "替代 " : "replaces ") + cur.replaces + " (" + cur.correction + ": " + cur.reason + ")" : "");
      st.dataset.number = cur.number;
    } else if (state === "finished") {
      st.textContent = lang === "zh" ? "草稿已生成（未签发，不作为证书）" : "draft ready (not issued, not valid as a certificate)";
      st.removeAttribute("data-number");
    } else {
      st.textContent = tr("no_cert");
      st.removeAttribute("data-number");
    }
    $("cert-docs").hidden = !(cur || state === "finished");
    updateControls();
  }
  // The documents need the token in a header, so they are fetched and handed over as a blob.
  function download(kind) {
    var id = chosen, out = $("issue-result");
    fetch(API + "/sessions/" + encodeURIComponent(id) + "/certificate." + kind,
          { headers: headers(), cache: "no-store" }).then(function (r) {
      if (!r.ok) return r.json().then(function (b) { answer(out, { status: r.status, body: b }); },
                                      function () { answer(out, { status: r.status, body: null }); });
      return r.blob().then(function (b) {
        var a = document.createElement("a");
        a.href = URL.createObjectURL(b);
        a.download = (currentCert || "draft-" + id) + "." + kind;
        document.body.appendChild(a);
        a.click();
        a.remove();
        setTimeout(function () { URL.revokeObjectURL(a.href); }, 60000);
      });
    }, function (e) { answer(out, { status: 0, error: String(e) }); });
  }
  $("cert-pdf").addEventListener("click", function () { download("pdf"); });
  $("cert-xml").addEventListener("click", function () { download("xml"); });
  var issueBody = null;  // what Issue it will send, once the number is shown
  function prepareIssue(body) {
    var out = $("issue-result");
    out.textContent = ""; out.removeAttribute("data-outcome");
    var ask = {};
    for (var k in body) ask[k] = body[k];
    ask.dry_run = true;
    post("/issue", ask).then(function (r) {
      if (!r.body || !r.body.ok) { answer(out, r); return; }
      issueBody = body;
      $("issue-number").textContent = r.body.number;
      $("issue-replaces").textContent = body.replaces
        ? (lang === "zh" ? "，替代 " : ", replacing ") + body.replaces + " (" + body.correction + ")" : "";
      $("issue-ask").hidden = false;
      $("issue-yes").focus();
    });
  }
  $("issue").addEventListener("click", function () { prepareIssue({}); });
  $("amend-toggle").addEventListener("click", function () {
    $("amend").hidden = !$("amend").hidden;
    if (!$("amend").hidden) $("amend-kind").focus();
  });
  $("amend-go").addEventListener("click", function () {
    var reason = $("amend-reason").value.trim();
    if (!reason) {
      answer($("issue-result"), { status: 400, body: { ok: false, error: { code: "bad_request",
        message: lang === "zh" ? "更正需要填写原因。" : "an amendment needs a reason" } } });
      $("amend-reason").focus();
      return;
    }
    prepareIssue({ replaces: currentCert, correction: $("amend-kind").value, reason: reason });
  });
  $("issue-no").addEventListener("click", function () { $("issue-ask").hidden = true; issueBody = null; });
  $("issue-yes").addEventListener("click", function () {
    if (!issueBody) return;
    var body = issueBody;
    issueBody = null;
    $("issue-ask").hidden = true;
    post("/issue", body).then(function (r) {
      if (answer($("issue-result"), r, (lang === "zh" ? "已签发，编号 " : "issued as ") +
                 (r.body && r.body.number))) {
        $("issue-result").dataset.number = r.body.number;
        $("amend").hidden = true;
        $("amend-reason").value = "";
      }
      loadCertAgain();
    });
  });

  // ---- past sessions (issue 25 item 4): the journal's, filtered and paged ------------------
  var PAGE = 20, pastOffset = 0;
  function loadPast() {
    var q = [["serial", "f-serial"], ["customer", "f-customer"], ["station", "f-station"],
             ["state", "f-state"], ["date", "f-date"]].map(function (f) {
      var v = $(f[1]).value.trim();
      return v ? f[0] + "=" + encodeURIComponent(v) : "";
    }).filter(function (x) { return x; });
    q.push("offset=" + pastOffset, "limit=" + PAGE);
    api("/sessions?" + q.join("&")).then(function (r) {
      var ul = $("past");
      ul.replaceChildren();
      if (!r.body || !r.body.ok) { answer($("past-count"), r); return; }
      var total = r.body.total || 0;
      $("past-count").removeAttribute("data-outcome");
      $("past-count").textContent = total + (lang === "zh" ? " 条" : (total === 1 ? " session" : " sessions"));
      $("past-count").dataset.total = String(total);
      r.body.sessions.forEach(function (x) {
        var li = el("li"), b = el("button");
        b.type = "button";
        b.dataset.session = x.id;
        b.appendChild(el("span", "sid", x.id));
        b.appendChild(el("span", "badge s-" + x.state, x.state));
        b.appendChild(el("span", "sub", [x.instrument_model, x.instrument_serial, x.customer].join(" · ")));
        b.appendChild(el("span", "sub", [x.station, x.created_at].join(" · ")));
        b.addEventListener("click", function () { choose(x.id, true, true); $("session-title").scrollIntoView(); });
        li.appendChild(b);
        ul.appendChild(li);
      });
      var pages = Math.max(1, Math.ceil(total / PAGE)), page = Math.floor(pastOffset / PAGE) + 1;
      $("past-page").textContent = page + " / " + pages;
      $("past-prev").disabled = pastOffset === 0;
      $("past-next").disabled = pastOffset + PAGE >= total;
    });
  }
  $("past-form").addEventListener("submit", function (ev) { ev.preventDefault(); pastOffset = 0; loadPast(); });
  $("past-prev").addEventListener("click", function () { pastOffset = Math.max(0, pastOffset - PAGE); loadPast(); });
  $("past-next").addEventListener("click", function () { pastOffset += PAGE; loadPast(); });

