// cogmap's building page: level tabs, the plan picture, a search box with suggestions, the
// route drawn over the plan (an SVG in plan pixels over the picture) and its steps.
// Plain JS, no build step, no CDN. The API is docs/web.md.
(function () {
  'use strict';
  const $ = id => document.getElementById(id);
  const name = decodeURIComponent(location.pathname.replace(/^\/buildings\//, '').replace(/\/$/, ''));
  const state = { building: null, level: null, answer: null };
  const SVG = 'http://www.w3.org/2000/svg';

  function api(path, params) {
    const q = new URLSearchParams();
    for (const [k, v] of Object.entries(params || {})) if (v) q.set(k, v);
    return fetch(path + (q.toString() ? '?' + q : '')).then(async r => {
      const body = await r.json();
      if (!r.ok) throw new Error(body.error || ('HTTP ' + r.status));
      return body;
    });
  }
  const plan = () => state.building.levels[0].plan;  // any level names the building

  function showMessage(text) {
    const m = $('message');
    m.hidden = !text;
    m.textContent = text || '';
  }

  // ---- level tabs and the plan picture
  function selectLevel(lv, focus) {
    state.level = lv;
    for (const b of $('tabs').children) {
      const on = b.dataset.plan === lv.plan;
      b.setAttribute('aria-selected', on);
      b.tabIndex = on ? 0 : -1;
      if (on && focus) b.focus();
    }
    const img = $('plan');
    img.src = lv.image;
    img.alt = 'plan of ' + (lv.level ? 'level ' + lv.level : lv.plan) + ', rooms and doors drawn';
    draw();
  }

  function buildTabs() {
    const tabs = $('tabs');
    state.building.levels.forEach((lv, i) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.setAttribute('role', 'tab');
      b.dataset.plan = lv.plan;
      b.textContent = lv.level || lv.plan;
      b.addEventListener('click', () => selectLevel(lv));
      b.addEventListener('keydown', e => {
        const n = state.building.levels.length;
        const step = { ArrowRight: 1, ArrowDown: 1, ArrowLeft: -1, ArrowUp: -1 }[e.key];
        if (step) { e.preventDefault(); selectLevel(state.building.levels[(i + step + n) % n], true); }
      });
      tabs.append(b);
    });
  }

  // ---- the route over the plan
  function draw() {
    const svg = $('overlay');
    svg.textContent = '';
    const lv = state.level;
    const [cols, rows] = lv.size_px;
    svg.setAttribute('viewBox', `-0.5 -0.5 ${cols} ${rows}`);
    for (const b of $('tabs').children) b.classList.remove('has-route');
    const a = state.answer;
    if (!a) return;
    for (const part of a.drawing) {
      const tab = [...$('tabs').children].find(b => b.dataset.plan === part.plan);
      if (tab) tab.classList.add('has-route');
    }
    const part = a.drawing.find(d => d.plan === lv.plan);
    if (!part) return;
    const r = Math.max(cols, rows) / 55;     // step discs readable at any plan size
    const line = document.createElementNS(SVG, 'polyline');
    line.id = 'route';
    line.setAttribute('points', part.points_px.map(p => p.join(',')).join(' '));
    line.setAttribute('stroke-width', r * 0.45);
    svg.append(line);
    for (const s of part.steps) {
      const g = document.createElementNS(SVG, 'g');
      g.setAttribute('class', 'step');
      g.dataset.step = s.n;
      const c = document.createElementNS(SVG, 'circle');
      c.setAttribute('cx', s.px[0]); c.setAttribute('cy', s.px[1]); c.setAttribute('r', r);
      c.setAttribute('stroke-width', r * 0.25);
      const t = document.createElementNS(SVG, 'text');
      t.setAttribute('x', s.px[0]); t.setAttribute('y', s.px[1]);
      t.setAttribute('font-size', r * 1.2);
      t.textContent = s.n;
      const title = document.createElementNS(SVG, 'title');
      title.textContent = s.n + '. ' + s.text;
      g.append(c, t, title);
      svg.append(g);
    }
  }

  function whyHref(extra) {
    const q = new URLSearchParams({ to: $('to').value.trim(), plan: plan(),
      profile: $('profile').value, back: location.pathname + location.search });
    if ($('from').value.trim()) q.set('from', $('from').value.trim());
    for (const [k, v] of Object.entries(extra || {})) q.set(k, v);
    return '/why?' + q;
  }

  function showAnswer(a) {
    state.answer = a;
    const ol = $('steps');
    ol.textContent = '';
    showMessage('');
    // what the steps do not say (a door the building file declares and the drawing shows
    // as wall: docs/json.md `notes`), under the steps as the text answer prints it
    const notes = $('notes');
    notes.textContent = '';
    notes.hidden = !(a && a.notes && a.notes.length);
    if (!a) { $('links').hidden = true; draw(); return; }
    for (const n of a.notes || []) {
      const li = document.createElement('li');
      li.textContent = n.text;
      notes.append(li);
    }
    const levels = a.from_level ? ` (${a.from_level} → ${a.to_level})` : '';
    $('summary').textContent = `From ${a.from_name} to ${a.to_name}${levels}: ` +
      `${Math.round(a.length_m)} m, ${a.turns} ${a.turns === 1 ? 'turning' : 'turnings'}`;
    a.steps.forEach((s, i) => {
      const li = document.createElement('li');
      li.textContent = s.text;
      const w = document.createElement('a');
      w.className = 'why';
      w.href = whyHref({ step: i + 1 });
      w.textContent = 'why?';
      w.setAttribute('aria-label', `why step ${i + 1}`);
      li.append(' ', w);
      ol.append(li);
    });
    $('why-link').href = whyHref();
    const q = new URLSearchParams({ to: $('to').value.trim(), plan: plan(), profile: $('profile').value });
    if ($('from').value.trim()) q.set('from', $('from').value.trim());
    $('png-link').href = '/api/route.png?' + q;
    $('links').hidden = false;
    const first = a.drawing.length && state.building.levels.find(l => l.plan === a.drawing[0].plan);
    if (first && first !== state.level) selectLevel(first); else draw();
  }

  let asked = 0;
  function route() {
    const to = $('to').value.trim();
    if (!to) return;
    const n = ++asked;
    const params = { to, from: $('from').value.trim(), profile: $('profile').value, plan: plan() };
    const q = new URLSearchParams(params);
    for (const [k, v] of [...q]) if (!v) q.delete(k);
    history.replaceState(null, '', location.pathname + '?' + q);
    $('summary').textContent = 'Finding the way…';
    api('/api/route', params).then(a => { if (n === asked) showAnswer(a); })
      .catch(e => {
        if (n !== asked) return;
        showAnswer(null);
        $('summary').textContent = 'No route';
        showMessage(e.message);
      });
  }

  // ---- a search box that suggests places as one types (combobox + listbox)
  function combo(input, list, onPick) {
    let items = [], active = -1, timer = null, seq = 0;
    const close = () => { list.hidden = true; input.setAttribute('aria-expanded', 'false'); active = -1; };
    function mark() {
      [...list.children].forEach((li, i) => li.setAttribute('aria-selected', i === active));
      const li = list.children[active];
      if (li) { input.setAttribute('aria-activedescendant', li.id); li.scrollIntoView({ block: 'nearest' }); }
    }
    function pick(i) {
      const it = items[i];
      if (!it) return;
      input.value = it.ask;
      close();
      onPick(it);
    }
    function render(body) {
      list.textContent = '';
      items = body.places;
      if (body.did_you_mean) {
        const li = document.createElement('li');
        li.className = 'hint';
        li.setAttribute('role', 'presentation');
        li.textContent = `No place called "${body.query}". Did you mean:`;
        list.append(li);
      }
      if (!items.length && !body.did_you_mean) {
        const li = document.createElement('li');
        li.className = 'hint';
        li.setAttribute('role', 'presentation');
        li.textContent = `No place called "${body.query}"`;
        list.append(li);
      }
      items.forEach((it, i) => {
        const li = document.createElement('li');
        li.id = input.id + '-opt-' + i;
        li.setAttribute('role', 'option');
        li.dataset.ask = it.ask;
        li.append(it.name);
        const k = document.createElement('span');
        k.className = 'kind';
        k.textContent = it.kind + (it.level ? ' · ' + it.level : '');
        li.append(k);
        li.addEventListener('mousedown', e => { e.preventDefault(); pick(i); });
        list.append(li);
      });
      active = -1;
      list.hidden = false;
      input.setAttribute('aria-expanded', 'true');
    }
    input.addEventListener('input', () => {
      clearTimeout(timer);
      const text = input.value.trim();
      if (!text) { close(); return; }
      timer = setTimeout(() => {
        const n = ++seq;
        api('/api/suggest', { q: text, plan: plan() }).then(b => { if (n === seq) render(b); })
          .catch(e => { if (n === seq) { items = []; render({ query: text, places: [] }); } });
      }, 120);
    });
    input.addEventListener('keydown', e => {
      if (e.key === 'ArrowDown' && items.length) { e.preventDefault(); active = (active + 1) % items.length; mark(); }
      else if (e.key === 'ArrowUp' && items.length) { e.preventDefault(); active = (active - 1 + items.length) % items.length; mark(); }
      else if (e.key === 'Enter' && !list.hidden && active >= 0) { e.preventDefault(); pick(active); }
      else if (e.key === 'Escape') close();
    });
    input.addEventListener('blur', () => setTimeout(close, 150));
  }

  // ---- start
  Promise.all([api('/api/buildings'), api('/api/profiles')]).then(([buildings, profiles]) => {
    state.building = buildings.find(b => b.name === name) || (name === '' && buildings[0]);
    if (!state.building) { showMessage(`no building or plan called "${name}" here`); return; }
    document.title = state.building.name + ' · cogmap';
    $('title').textContent = state.building.name;
    const sel = $('profile');
    for (const p of profiles.profiles) {
      const o = document.createElement('option');
      o.value = p.name;
      o.textContent = p.name;
      o.title = p.description;
      if (p.name === profiles.default) o.selected = true;
      sel.append(o);
    }
    buildTabs();
    selectLevel(state.building.levels[0]);
    combo($('to'), $('to-list'), route);
    combo($('from'), $('from-list'), () => { if ($('to').value.trim()) route(); });
    sel.addEventListener('change', () => { if (state.answer || $('to').value.trim()) route(); });
    $('ask').addEventListener('submit', e => { e.preventDefault(); route(); });
    const q = new URLSearchParams(location.search);
    if (q.get('profile')) sel.value = q.get('profile');
    if (q.get('from')) $('from').value = q.get('from');
    if (q.get('to')) { $('to').value = q.get('to'); route(); }
  }).catch(e => showMessage(e.message));
})();
