"""Keyboard and contrast checks for the dashboard (issue 25 item 7), shared by day_flow.py,
phone_flow.py and dashboard_test.py.

Keyboard: a control is reached with Tab from the page's top (so the order is the page's) and
operated with Enter or Space; its focus ring (WCAG 2.4.7) is the focused element's computed
outline or box-shadow, which must be drawn and differ from the same element unfocused.

Contrast (WCAG 2.x, 1.4.3 AA): the page reports, for every visible element with text of its own,
its computed colour, the background colours from it up to the first opaque one, its font size
and weight; the ratio is computed here, with the relative-luminance formula of WCAG 2.x written
out below, not by the page."""

from selenium.webdriver.common.action_chains import ActionChains
from selenium.webdriver.common.keys import Keys


def check(cond, what):
    if not cond:
        raise AssertionError(what)


def active_id(driver):
    return driver.execute_script("var a = document.activeElement; return a ? a.id : ''")


RING_JS = """
var e = document.querySelector(arguments[0]), s = getComputedStyle(e);
return [s.outlineStyle, s.outlineWidth, s.outlineColor, s.boxShadow];"""


UNFOCUSED_RING_JS = """
var e = document.querySelector(arguments[0]);
if (document.activeElement === e) return null;
var s = getComputedStyle(e);
return [s.outlineStyle, s.outlineWidth, s.outlineColor, s.boxShadow];"""


def ring_drawn(ring):
    """An outline of some width, or a box-shadow."""
    outline = ring[0] != "none" and ring[1] not in ("0px", "")
    return outline or ring[3] not in ("none", "")


def selector(target):
    """An element id, or a CSS selector (starting with '#', '.', '[' or holding a space)."""
    return target if target[0] in "#.[" or " " in target else "#" + target


# The focused element's id, whether it is the target, and whether the target comes after it in
# the document (then Tab goes forwards to it, else Shift+Tab backwards): one round trip.
WHERE_JS = """
var a = document.activeElement, t = document.querySelector(arguments[0]);
var after = !a || a === document.body || !t ||
  !!(a.compareDocumentPosition(t) & Node.DOCUMENT_POSITION_FOLLOWING);
return [a ? a.id : '', !!(a && t && a === t), after];"""


def tab_to(driver, target, limit=250, from_top=False):
    """Tab from where the focus is (or from the page's top) until `target` (an id or a
    selector) has the focus, as a keyboard user would: forwards to a control further down,
    Shift+Tab back to one above. Checks its focus ring is drawn and differs from its unfocused
    look (WCAG 2.4.7). Returns the ids went through."""
    sel = selector(target)
    at_body = driver.execute_script(
        "return !document.activeElement || document.activeElement === document.body")
    if from_top or at_body:
        # Focusing the body moves the sequential focus starting point to the page's top (after
        # a focused control is hidden, the point stays where it was, mid-page).
        driver.execute_script("document.activeElement && document.activeElement.blur();"
                              "document.body.tabIndex = -1; document.body.focus();"
                              "document.body.removeAttribute('tabindex'); window.scrollTo(0, 0);")
    # Its look unfocused, read only while it is not the focused element (in the same script, so
    # a focus the page moves there meanwhile, as the token panel does to its input, cannot be
    # read as "unfocused"); Tab away first if it has the focus, then come back below.
    unfocused = None
    for _ in range(20):
        unfocused = driver.execute_script(UNFOCUSED_RING_JS, sel)
        if unfocused is not None:
            break
        ActionChains(driver).send_keys(Keys.TAB).perform()
    check(unfocused is not None, f"{sel} keeps the focus after 20 Tabs")
    now, there, after = driver.execute_script(WHERE_JS, sel)
    seen = [now]
    for _ in range(limit):
        if there:
            ring = driver.execute_script(RING_JS, sel)
            check(ring_drawn(ring), f"{sel} has no visible focus ring: {ring}")
            check(ring != unfocused, f"{sel} looks the same focused and not: {ring}")
            return seen
        if after:
            ActionChains(driver).send_keys(Keys.TAB).perform()
        else:
            ActionChains(driver).key_down(Keys.SHIFT).send_keys(Keys.TAB).key_up(Keys.SHIFT) \
                .perform()
        now, there, _ = driver.execute_script(WHERE_JS, sel)
        seen.append(now)
    raise AssertionError(f"{sel} not reached with {'Tab' if after else 'Shift+Tab'}; went "
                         f"through {seen}")


# The focused element, where it is in the page and its focus ring: [name, x, y, container, cx,
# cy, ring] (ring as RING_JS gives it). Inside a scrolled list (the sessions, the past
# sessions) x, y are the list's box in the page and cx, cy the element's place in the list's
# content (Chrome scrolls a list to centre the control it focuses, so two looks at the view
# would compare scroll positions, not places).
STOP_JS = """
var a = document.activeElement;
if (!a || a === document.body) return null;
var name = a.id || a.tagName.toLowerCase() + (a.dataset.session ? ':' + a.dataset.session : '');
var r = a.getBoundingClientRect(), st = getComputedStyle(a);
var ring = [st.outlineStyle, st.outlineWidth, st.outlineColor, st.boxShadow];
for (var c = a.parentElement; c && c !== document.body; c = c.parentElement) {
  var o = getComputedStyle(c).overflowY;
  if ((o === "auto" || o === "scroll") && c.scrollHeight > c.clientHeight) {
    var cr = c.getBoundingClientRect();
    return [name, cr.left + scrollX, cr.top + scrollY, c.id,
            r.left - cr.left + c.scrollLeft, r.top - cr.top + c.scrollTop, ring];
  }
}
return [name, r.left + scrollX, r.top + scrollY, "", 0, 0, ring];"""


def check_tab_order(driver, where, limit=200):
    """Every tab stop from the page's top to its end, in one column (a phone): each shows a focus
    ring, and each is below the one before or beside it on the same line, so the order of the
    tab stops follows the page as it is read (issue 25 item 7). Returns the stops' names."""
    driver.execute_script("document.activeElement && document.activeElement.blur();"
                          "document.body.tabIndex = -1; document.body.focus();"
                          "document.body.removeAttribute('tabindex'); window.scrollTo(0, 0);")
    stops = []
    for _ in range(limit):
        ActionChains(driver).send_keys(Keys.TAB).perform()
        stop = driver.execute_script(STOP_JS)
        if stop is None or (stops and stop[0] == stops[0][0]):
            break  # out of the page, or round to its first stop again
        if stops and stop[0] == stops[-1][0]:
            continue  # a date field's month, day and year are one element
        check(ring_drawn(stop[6]), f"{where}: the tab stop {stop[0]} has no focus ring: {stop[6]}")
        stops.append(stop)
    else:
        raise AssertionError(f"{where}: more than {limit} tab stops")
    for before, after in zip(stops, stops[1:]):
        # Below it (its top lower), or on the same line (tops within 8 px: a row's buttons of
        # other heights) to its right; within one list, by their places in it.
        inside = after[3] and after[3] == before[3]
        (bx, by), (ax, ay) = (before[4:6], after[4:6]) if inside else (before[1:3], after[1:3])
        below = ay > by + 1
        beside = abs(ay - by) <= 8 and ax > bx
        # Into a list and out of it, the list's box stands for its controls.
        same_box = not inside and (after[3] or before[3]) and abs(ay - by) <= 1 and ax == bx
        check(below or beside or same_box,
              f"{where}: the tab stop {after[0]} at ({ax:.0f}, {ay:.0f}) comes after "
              f"{before[0]} at ({bx:.0f}, {by:.0f}) but is above it")
    print(f"{where}: {len(stops)} tab stops, in the page's reading order")
    return [s[0] for s in stops]


def press(driver, target, key="enter"):
    """Tab to the control and operate it with Enter or Space."""
    tab_to(driver, target)
    ActionChains(driver).send_keys(Keys.SPACE if key == "space" else Keys.ENTER).perform()


def type_into(driver, element_id, text):
    tab_to(driver, element_id)
    ActionChains(driver).send_keys(text).perform()


def clear_field(driver, element_id):
    """Select all and delete, by keyboard, in the focused field."""
    tab_to(driver, element_id)
    ActionChains(driver).key_down(Keys.CONTROL).send_keys("a").key_up(Keys.CONTROL) \
        .send_keys(Keys.DELETE).perform()


# ---- contrast ---------------------------------------------------------------------------------

# Every element with a text node of its own that is rendered (a box, not visibility:hidden, not
# inside a closed <details> or a hidden ancestor); SVG <text> by its fill; an empty field's
# placeholder by its ::placeholder colour. The colours are the
# computed ones (rgb()/rgba() strings); the chain is the element's own background and its
# ancestors' up to the first opaque one, innermost first, each with the element's opacity.
# Disabled controls are left out: WCAG 1.4.3 exempts inactive user-interface components.
CONTRAST_JS = """
var out = [];
function own(e) {
  for (var n = e.firstChild; n; n = n.nextSibling)
    if (n.nodeType === 3 && n.nodeValue.trim()) return n.nodeValue.trim();
  return "";
}
function alpha(c) { var m = /rgba\\(.*,\\s*([\\d.]+)\\)/.exec(c); return m ? Number(m[1]) : 1; }
var all = document.body.querySelectorAll("*");
for (var i = 0; i < all.length; i++) {
  var e = all[i], text = own(e);
  if (!text || e.closest("script, style, option")) continue;
  if (e.closest("[disabled]")) continue;
  var r = e.getBoundingClientRect();
  if (r.width === 0 || r.height === 0) continue;
  var s = getComputedStyle(e);
  if (s.visibility !== "visible") continue;
  var svg = e instanceof SVGElement;
  var chain = [], op = 1;
  for (var a = e; a && a.nodeType === 1; a = a.parentElement) {
    var st = getComputedStyle(a);
    op *= Number(st.opacity);
    if (a instanceof SVGElement) continue;
    var bg = st.backgroundColor;
    if (alpha(bg) > 0) chain.push(bg);
    if (alpha(bg) >= 1) break;
  }
  push(e, text, svg ? s.fill : s.color, chain, op, s);
}
// An empty field's placeholder is text too, in its ::placeholder colour.
var fields = document.querySelectorAll("input[placeholder]");
for (var j = 0; j < fields.length; j++) {
  var f = fields[j], fr = f.getBoundingClientRect(), fs = getComputedStyle(f);
  if (f.value || fr.width === 0 || fs.visibility !== "visible") continue;
  var ch = [], o = 1;
  for (var b = f; b && b.nodeType === 1; b = b.parentElement) {
    var bs = getComputedStyle(b);
    o *= Number(bs.opacity);
    if (alpha(bs.backgroundColor) > 0) ch.push(bs.backgroundColor);
    if (alpha(bs.backgroundColor) >= 1) break;
  }
  push(f, f.placeholder, getComputedStyle(f, "::placeholder").color, ch, o, fs);
}
function push(e, text, color, chain, op, s) {
  out.push({id: e.id, tag: e.tagName.toLowerCase(), cls: String(e.className.baseVal !== undefined
            ? e.className.baseVal : e.className), text: text.slice(0, 40),
            color: color, chain: chain, opacity: op,
            size: parseFloat(s.fontSize), weight: Number(s.fontWeight) || 400});
}
return out;"""


def parse_rgba(text):
    """'rgb(1, 2, 3)' or 'rgba(1, 2, 3, 0.5)' → (r, g, b, a) with r, g, b in 0–255."""
    inner = text[text.index("(") + 1:text.rindex(")")]
    parts = [float(p) for p in inner.replace("/", ",").replace(" ", ",").split(",") if p]
    return (parts[0], parts[1], parts[2], parts[3] if len(parts) > 3 else 1.0)


def over(top, bottom):
    """Source-over compositing of `top` (with alpha) on an opaque `bottom`."""
    a = top[3]
    return tuple(top[i] * a + bottom[i] * (1 - a) for i in range(3)) + (1.0,)


def luminance(rgb):
    """WCAG 2.x relative luminance: the sRGB channels linearised, then
    0.2126 R + 0.7152 G + 0.0722 B."""
    def lin(c8):
        c = c8 / 255.0
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    r, g, b = (lin(c) for c in rgb[:3])
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def ratio(fg, bg):
    """(L1 + 0.05) / (L2 + 0.05), L1 the lighter."""
    l1, l2 = sorted((luminance(fg), luminance(bg)), reverse=True)
    return (l1 + 0.05) / (l2 + 0.05)


def large(size_px, weight):
    """WCAG's large text: 18 pt (24 px), or 14 pt (18.66 px) bold."""
    return size_px >= 24 or (size_px >= 18.66 and weight >= 700)


def contrast_failures(driver):
    """Every visible text element below AA: [(ratio, needed, element)], and the count checked."""
    failures = []
    elements = driver.execute_script(CONTRAST_JS)
    for e in elements:
        # The effective background: the chain composited from the outermost (opaque) inwards;
        # white where nothing is opaque (the canvas).
        bg = (255.0, 255.0, 255.0, 1.0)
        for c in reversed(e["chain"]):
            bg = over(parse_rgba(c), bg)
        fg = parse_rgba(e["color"])
        fg = over((fg[0], fg[1], fg[2], fg[3] * e["opacity"]), bg)
        need = 3.0 if large(e["size"], e["weight"]) else 4.5
        got = ratio(fg, bg)
        if got < need:
            failures.append((round(got, 2), need, e))
    return failures, len(elements)


def check_contrast(driver, where):
    failures, n = contrast_failures(driver)
    check(n > 0, f"{where}: no text element found to check")
    check(not failures, f"{where}: {len(failures)} of {n} text elements below WCAG AA: " +
          "; ".join(f"{r} < {need} {e['tag']}#{e['id']}.{e['cls']} {e['text']!r} {e['color']} on "
                    f"{e['chain']}" for r, need, e in failures[:12]))
    print(f"contrast {where}: {n} text elements, all at WCAG AA")
    return n
