  // Inlined into dashboard.html's script at its @include line (cmake/AssembleDashboard.cmake),
  // inside the page's one function, so it shares its helpers ($, api, el, …).
  // ---- language (issue 25 item 6): the spec's terms; item names come from the result value --
  var T = {
    en: {},
    zh: {
      console: "操作台", token: "令牌", access_token: "访问令牌", use: "使用", forget: "清除",
      session: "校准记录", progress: "进度", time_left: "剩余时间", run: "测量组", readings: "读数",
      step: "步骤：", action_needed: "需要操作员确认", confirm: "确认", controls: "控制",
      pause: "本组结束后暂停", pause_now: "立即暂停", resume: "继续", abort: "中止…",
      abort_yes: "中止该校准", keep: "继续运行", results: "校准结果（附录B）",
      no_results: "尚未计算出结果。", item: "项目", value: "值", statement: "说明",
      point: "校准点（°）", certificate: "校准证书",
      supplementary: "补充结果：规范以外（IEEE Std 952 阿伦方差），不属于附录B项目",
      no_cert: "尚无证书：校准完成后生成草稿。", pdf: "下载 PDF", dcc: "下载 DCC（XML）",
      issue: "签发…", amend: "更正…", correction: "更正方式", amendment: "修改", substitution: "替换",
      reason: "原因", amend_go: "准备更正", will_take: "将使用证书编号", issue_yes: "签发",
      cancel: "取消", plot_e: "E 读数：Mᵢ − Sᵢ", plot_bs: "Bs 读数：静止时陀螺输出",
      plot_lab: "实验室环境", note_e: "Mᵢ − Sᵢ（陀螺 − 转台），角秒，每个 E 读数；结果见上表",
      note_bs: "静止时陀螺读数，角秒，随 t（s）；结果见上表",
      note_temp: "温度，°C，随站时间（s）；每 2 s 读取",
      log: "事件记录（站时间；第二列为墙钟时间）", sessions: "当前校准", past: "历史校准",
      f_serial: "仪器编号", f_customer: "委托方", f_station: "校准站", f_state: "状态",
      f_date: "日期（UTC）", any: "全部", search: "查找", prev: "上一页", next: "下一页",
      stations: "校准站"
    }
  };
  var EN = {};  // the page's own English, read once from the markup
  Array.prototype.forEach.call(document.querySelectorAll("[data-t]"), function (n) {
    EN[n.dataset.t] = n.textContent;
  });
  var lang = null;
  try { lang = localStorage.getItem("gyrocal.lang"); } catch (e) { /* private mode */ }
  if (lang !== "zh" && lang !== "en")
    lang = /^zh/i.test(navigator.language || "") ? "zh" : "en";
  function tr(key, en) { return lang === "zh" && T.zh[key] ? T.zh[key] : (en || EN[key] || key); }
  function applyLang() {
    document.documentElement.lang = lang === "zh" ? "zh-CN" : "en";
    Array.prototype.forEach.call(document.querySelectorAll("[data-t]"), function (n) {
      n.textContent = tr(n.dataset.t);
    });
    $("lang").textContent = lang === "zh" ? "English" : "中文";
    if (lastResults) renderResults(lastResults);
    redraw();
  }
  $("lang").addEventListener("click", function () {
    lang = lang === "zh" ? "en" : "zh";
    try { localStorage.setItem("gyrocal.lang", lang); } catch (e) { /* private mode */ }
    applyLang();
  });
  var scope = null;           // the token's scope, from /whoami: which controls to show
  var readOnly = false;       // a past session opened from the list: watched, never driven
  var lastResults = null;     // the last /results body shown
  var currentCert = null;     // the session's current issued certificate's number, if any
  var sessionState = null;
