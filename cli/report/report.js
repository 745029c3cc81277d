// Builds report.html's charts and tables from the run's JSON files (embedded in the page).
// Every number shown in a table carries its exact value in data-value and its JSON path in
// data-key, so that a test can compare the page with the files. When done, the page records
// a self-check in <body data-status="...">: charts drawn, their sizes, errors, and the
// resources the page loaded (there must be none).
(function () {
  'use strict';
  function data(id) { return JSON.parse(document.getElementById(id).textContent); }
  var models = data('models-data'), gains = data('gains-data'), analysis = data('analysis-data');
  var run = data('run-data');
  var pending = [];
  var config = { responsive: true, displaylogo: false };
  var colors = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#8c564b'];

  function fmt(v) {
    if (v === null || v === undefined) return '–';
    if (typeof v !== 'number') return String(v);
    if (v === 0) return '0';
    var a = Math.abs(v);
    return (a >= 1e5 || a < 1e-3) ? v.toExponential(3) : String(Number(v.toPrecision(5)));
  }
  // 1st, 2nd, 3rd, 4th, ..., 11th, 12th, 13th, ..., 21st, 22nd, 23rd, ..., 111th.
  function ordinal(n) {
    var tens = n % 100, suffix = 'th';
    if (tens < 11 || tens > 13) suffix = ['th', 'st', 'nd', 'rd'][n % 10] || 'th';
    return n + suffix;
  }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    for (var k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  // A table; cells are strings or {value, key}.
  function table(target, head, rows, selected) {
    var t = el('table'), tr = el('tr');
    head.forEach(function (h) { tr.appendChild(el('th', {}, h)); });
    t.appendChild(tr);
    rows.forEach(function (row, i) {
      var r = el('tr', selected === i ? { 'class': 'selected' } : {});
      row.forEach(function (c) {
        if (c !== null && typeof c === 'object') {
          var attrs = {};
          if (c.key) attrs['data-key'] = c.key;
          if (typeof c.value === 'number') attrs['data-value'] = String(c.value);
          r.appendChild(el('td', attrs, c.text !== undefined ? c.text : fmt(c.value)));
        } else {
          r.appendChild(el('td', {}, c === undefined ? '–' : String(c)));
        }
      });
      t.appendChild(r);
    });
    document.getElementById(target).appendChild(t);
  }
  function cell(value, key) { return { value: value, key: key }; }
  // Titles are left-aligned, clear of the toolbar Plotly puts at the top right (the browser
  // test checks that no title's box meets the toolbar's).
  function plot(id, traces, layout) {
    layout = Object.assign({ margin: { l: 60, r: 20, t: 36, b: 46 }, hovermode: 'closest',
                             legend: { orientation: 'h', y: -0.2 } }, layout);
    if (typeof layout.title === 'string') layout.title = {text: layout.title};
    if (layout.title) layout.title = Object.assign({x: 0.01, xanchor: 'left'}, layout.title);
    pending.push(Plotly.newPlot(id, traces, layout, config));
  }
  function line(x, y, name, extra) {
    return Object.assign({ x: x, y: y, name: name, type: 'scattergl', mode: 'lines' }, extra || {});
  }

  // ---- 1. Data
  var rec = models.recording || null;
  var files = (models.data && models.data.files) || [];
  document.getElementById('subtitle').textContent =
    'identune ' + (models.identune || '') + ' · ' + files.join(', ') +
    ' · selected ' + (models.selected_structure || 'order ' + models.selected_order);
  if (rec) {
    var split = rec.estimation_samples * (models.data.Ts_s || 0);
    document.getElementById('data-summary').textContent = models.data.samples + ' samples at Ts ' +
        fmt(models.data.Ts_s) + ' s; estimation on the first ' + rec.estimation_samples +
        ' samples (to ' + fmt(split) + ' s), validation on the rest' +
        (rec.stride > 1 ? '; plotted every ' + ordinal(rec.stride) + ' sample' : '') + '.';
    plot('chart-data', [
      line(rec.time_s, rec.u, 'input u', { yaxis: 'y2', line: { color: '#7f7f7f', width: 1 } }),
      line(rec.time_s, rec.y, 'output y', { line: { color: colors[0], width: 1 } })
    ], {
      title: 'Recording (' + (rec.file || '') + ')', xaxis: { title: 'time [s]' },
      yaxis: { title: 'y', domain: [0.38, 1] }, yaxis2: { title: 'u', domain: [0, 0.3] },
      shapes: [{ type: 'line', xref: 'x', yref: 'paper', x0: split, x1: split, y0: 0, y1: 1,
                 line: { dash: 'dash', color: '#a4441b' } }],
      annotations: [{ x: split, y: 1, xref: 'x', yref: 'paper', text: 'validation →', showarrow: false,
                      xanchor: 'left', yanchor: 'bottom' }]
    });
  }

  // ---- 2. Models
  // A model's name: its structure code; files written before structures name orders, and
  // the per-model series are keyed by the order for the linear all-pole structures.
  function structureOf(m) {
    return (m.structure || 'P' + m.order + 'D') + (m.input && m.input.deadzone ? ' + dead zone' : '');
  }
  function keyName(key) { return /^[0-9]+$/.test(key) ? 'P' + key + 'D' : key; }
  var selectedIndex = models.selected_model;
  if (selectedIndex === undefined) {
    selectedIndex = 0;
    models.models.forEach(function (m, i) { if (m.order === models.selected_order) selectedIndex = i; });
  }
  var rows = models.models.map(function (m, i) {
    var params = Object.keys(m.parameters).filter(function (k) {
      return k !== 'output_offset' && k !== 'initial_input_level' && k !== 'delay_s';
    }).map(function (k) {
      var sd = m.stddev[k];
      return k + ' ' + fmt(m.parameters[k]) + (sd === null || sd === undefined ? '' : ' ± ' + fmt(sd));
    }).join(', ');
    var p = 'models[' + i + '].';
    return [structureOf(m) + (i === selectedIndex ? ' (recommended)' : ''), params,
            cell(m.delay_s, p + 'delay_s'), cell(m.fit_percent.estimation, p + 'fit_percent.estimation'),
            cell(m.fit_percent.validation, p + 'fit_percent.validation'), cell(m.aic, p + 'aic'),
            cell(m.bic, p + 'bic'), cell(m.fpe, p + 'fpe'),
            m.residuals.autocorrelation_lags_outside_99 + ' / ' + m.residuals.cross_correlation_lags_outside_99];
  });
  table('models-table', ['structure', 'parameters ± sd', 'deadtime [s]', 'fit % est.', 'fit % val.',
                         'AIC', 'BIC', 'FPE', 'lags outside 99 % (auto / cross)'], rows, selectedIndex);
  document.getElementById('models-reason').textContent = 'Recommendation: ' + (models.selection_reason || '');
  if (rec) {
    var start = Math.floor(rec.estimation_samples / rec.stride);
    var cut = function (v) { return v.slice(start); };
    var traces = [line(cut(rec.time_s), cut(rec.y), 'measured', { line: { color: '#000', width: 1 } })];
    Object.keys(rec.simulated).forEach(function (order, i) {
      traces.push(line(cut(rec.time_s), cut(rec.simulated[order]), keyName(order),
                       { line: { color: colors[(i + 1) % colors.length], width: 1.5 } }));
    });
    plot('chart-validation', traces, { title: 'Validation data: measured and simulated output',
                                       xaxis: { title: 'time [s]' }, yaxis: { title: 'y' } });
    var res = [], band = 0;
    Object.keys(rec.residuals).forEach(function (order, i) {
      var r = rec.residuals[order];
      band = r.band_99 || band;
      res.push({ x: r.autocorrelation.map(function (_, k) { return k; }), y: r.autocorrelation,
                 name: keyName(order), type: 'scatter', mode: 'lines+markers',
                 marker: { size: 3 }, line: { color: colors[(i + 1) % colors.length] } });
    });
    var lags = res.length ? res[0].x.length - 1 : 1;
    plot('chart-residuals', res, {
      title: 'Residual autocorrelation with its 99 % band', xaxis: { title: 'lag [samples]' },
      yaxis: { title: 'r_e' },
      shapes: [band, -band].map(function (b) {
        return { type: 'line', x0: 0, x1: lags, y0: b, y1: b, line: { dash: 'dot', color: '#a4441b' } };
      })
    });
  }

  // The recommended model's dead zone: the effective input v = dz(u) against the command u,
  // with the recordings' steady states, (u, (y - offset) / K), where the model says they lie.
  var sc0 = models.static_characteristic;
  if (sc0) {
    var staticDiv = document.getElementById('chart-static');
    staticDiv.style.display = '';
    plot('chart-static', [
      line(sc0.u, sc0.v, 'model ' + keyName(sc0.model) + ': v = dz(u)', { line: { color: colors[0] } }),
      { x: sc0.points.u, y: sc0.points.v, name: 'settled holds: (y - offset) / K', type: 'scatter',
        mode: 'markers', marker: { size: 6, color: '#000' } }
    ], { title: 'Static characteristic: effective input against command (dead zone [' + fmt(sc0.lower) + ', ' +
                fmt(sc0.upper) + ']' + (sc0.assumed_symmetric ? ', lower side assumed symmetric' : '') + ')',
         xaxis: { title: 'command u' }, yaxis: { title: 'effective input v' } });
  }

  // ---- 3. Frequency response (the paper's Fig. 12): every model's sampled response over
  // Welch's estimate with its confidence band; unreliable bins (low coherence or no input
  // power) are drawn hollow and without a band, so they cannot pass for data.
  var fr = models.frequency_response;
  if (fr) {
    var e = fr.empirical, wm = fr.frequency_rad_per_s, bode = [];
    var good = { w: [], mag: [], ph: [], mu: [], md: [], pu: [], pd: [], g2: [] };
    var poor = { w: [], mag: [], ph: [], g2: [] };
    e.frequency_rad_per_s.forEach(function (w, i) {
      if (e.magnitude_db[i] === null) return;
      if (e.reliable[i]) {
        good.w.push(w); good.mag.push(e.magnitude_db[i]); good.ph.push(e.phase_deg[i]);
        good.mu.push(e.magnitude_db_high[i] - e.magnitude_db[i]);
        good.md.push(e.magnitude_db[i] - e.magnitude_db_low[i]);
        good.pu.push(e.phase_deg_high[i] - e.phase_deg[i]);
        good.pd.push(e.phase_deg[i] - e.phase_deg_low[i]);
        good.g2.push(e.coherence[i]);
      } else {
        poor.w.push(w); poor.mag.push(e.magnitude_db[i]); poor.ph.push(e.phase_deg[i]);
        poor.g2.push(e.coherence[i]);
      }
    });
    var band = Math.round(100 * e.confidence) + ' % band';
    function bars(plus, minus) {
      return { type: 'data', symmetric: false, array: plus, arrayminus: minus, color: '#555',
               thickness: 1, width: 2 };
    }
    var filled = { color: '#000', size: 5 }, hollow = { color: '#aaa', size: 5, symbol: 'circle-open' };
    bode.push(line(good.w, good.mag, 'estimate (' + band + ')',
                   { type: 'scatter', mode: 'markers', marker: filled, error_y: bars(good.mu, good.md) }));
    bode.push(line(good.w, good.ph, 'estimate phase', { type: 'scatter', mode: 'markers', marker: filled,
                   error_y: bars(good.pu, good.pd), xaxis: 'x2', yaxis: 'y2', showlegend: false }));
    bode.push(line(poor.w, poor.mag, 'unreliable (low coherence or no input power)',
                   { type: 'scatter', mode: 'markers', marker: hollow }));
    bode.push(line(poor.w, poor.ph, 'unreliable phase', { type: 'scatter', mode: 'markers', marker: hollow,
                   xaxis: 'x2', yaxis: 'y2', showlegend: false }));
    bode.push(line(good.w, good.g2, 'coherence', { type: 'scatter', mode: 'markers', xaxis: 'x3',
                   yaxis: 'y3', marker: { color: '#555', size: 4 } }));
    bode.push(line(poor.w, poor.g2, 'coherence (unreliable)', { type: 'scatter', mode: 'markers',
                   xaxis: 'x3', yaxis: 'y3', marker: hollow, showlegend: false }));
    // The view: up to twice the highest reliable bin, where the estimate can judge a model.
    var wTop = good.w.length ? Math.min(wm[wm.length - 1], 2 * good.w[good.w.length - 1])
                             : wm[wm.length - 1];
    var magRange = [Infinity, -Infinity], phRange = [Infinity, -Infinity];
    function widen(range, v) { if (v !== null) { range[0] = Math.min(range[0], v); range[1] = Math.max(range[1], v); } }
    good.w.forEach(function (w, i) {
      widen(magRange, good.mag[i] - good.md[i]); widen(magRange, good.mag[i] + good.mu[i]);
      widen(phRange, good.ph[i] - good.pd[i]); widen(phRange, good.ph[i] + good.pu[i]);
    });
    var rows = [];
    Object.keys(fr.models).forEach(function (order, i) {
      var c = colors[(i + 1) % colors.length], m = fr.models[order];
      bode.push(line(wm, m.magnitude_db, keyName(order), { type: 'scatter', line: { color: c } }));
      bode.push(line(wm, m.phase_deg, keyName(order), { type: 'scatter', line: { color: c },
                     xaxis: 'x2', yaxis: 'y2', showlegend: false }));
      wm.forEach(function (w, k) {
        if (w <= wTop) { widen(magRange, m.magnitude_db[k]); widen(phRange, m.phase_deg[k]); }
      });
      var a = fr.agreement[order], key = 'frequency_response.agreement.' + order + '.';
      rows.push([keyName(order), cell(a.inside_band, key + 'inside_band'),
                 cell(a.reliable_bins, key + 'reliable_bins'), cell(a.rms_error_db, key + 'rms_error_db'),
                 cell(a.rms_error_deg, key + 'rms_error_deg')]);
    });
    function padded(range) {
      if (!isFinite(range[0])) return undefined;
      var pad = 0.08 * Math.max(range[1] - range[0], 1);
      return [range[0] - pad, range[1] + pad];
    }
    var logX = [Math.log10(wm[0]), Math.log10(wTop)];
    plot('chart-bode', bode, {
      title: 'Bode diagram of the models (sampled at Ts, as the data are) over the estimate',
      grid: { rows: 3, columns: 1, pattern: 'independent' },
      xaxis: { type: 'log', matches: 'x3', range: logX }, xaxis2: { type: 'log', matches: 'x3', range: logX },
      xaxis3: { type: 'log', title: 'frequency [rad/s]', range: logX },
      yaxis: { title: 'magnitude [dB]', range: padded(magRange) },
      yaxis2: { title: 'phase [deg]', range: padded(phRange) },
      yaxis3: { title: 'coherence', range: [0, 1.05] }
    });
    table('frequency-table', ['model', 'inside the ' + band, 'of reliable bins', 'rms error [dB]',
                              'rms error [deg]'], rows,
          Object.keys(fr.models).indexOf(models.selected_key !== undefined ? models.selected_key :
                                         String(models.selected_order)));
    document.getElementById('frequency-note').textContent =
        "Welch's estimate: " + e.segments + ' Hann segments of ' + e.segment_samples +
        ' samples (50 % overlap, resolution ' + fmt(e.resolution_rad_per_s) + ' rad/s), ' +
        fmt(e.effective_averages) + ' effective averages. A bin is reliable where the input ' +
        'carries power and the band is narrower than -6/+3.5 dB and 30 deg; the band is that of ' +
        'the random error. Phases of models and estimate are both continuous from the lowest ' +
        'frequency.' + (e.segment_limited ? ' The records are short for the plant\'s response: ' +
        'narrow features (a sharp resonance) appear flattened.' : '');
  }

  // ---- 4. Controller
  // The objective tuned for (the set-point ISE in files that name none) and, with a
  // measurement filter, its Tf in place of N (which then does not act); a tuned N says so.
  var named = gains.objective && gains.objective.name !== undefined;
  var objectiveLabel = named ? gains.objective.name : 'ISE';
  var filtered = gains.filter_order > 0;
  var cards = [
    ['Kp', gains.Kp], ['Ti [s]', gains.Ti], ['Td [s]', gains.Td], ['b', gains.b],
    filtered ? ['Tf [s] (filter of order ' + gains.filter_order + ')', gains.Tf] :
               [gains.N_tuned ? 'N (tuned)' : 'N', gains.N],
    [objectiveLabel, gains.objective && (named ? gains.objective.value : gains.objective.ise)],
    ['Ms', gains.Ms]
  ];
  var keys = [
    'Kp', 'Ti', 'Td', 'b', filtered ? 'Tf' : 'N', named ? 'objective.value' : 'objective.ise', 'Ms'
  ];
  cards.forEach(function (c, i) {
    var card = el('div', { 'class': 'card' });
    card.appendChild(el('b', { 'data-key': 'gains.' + keys[i], 'data-value': String(c[1]) }, fmt(c[1])));
    card.appendChild(el('span', {}, c[0]));
    document.getElementById('controller-summary').appendChild(card);
  });
  var ga = gains.ga || {};
  table('controller-table', ['setting', 'value'], [
    [
      'Ms limit (' + (gains.ms_loop || 'continuous') + ' loop)',
      cell(gains.ms_limit, 'gains.ms_limit')
    ],
    ['Ts [s]', cell(gains.Ts, 'gains.Ts')],
    [
      'GA',
      (ga.population || '?') + ' × ' + (ga.generations || '?') + ', crossover ' + ga.crossover +
          ', mutation ' + ga.mutation + ', selective pressure ' + ga.selective_pressure +
          ', seed ' + ga.seed
    ],
    ['encoding', ga.encoding || ''], ['evaluations', cell(ga.evaluations, 'gains.ga.evaluations')],
    [
      'objective',
      objectiveLabel + ' over ' + fmt(gains.objective && gains.objective.horizon_s) + ' s (' +
          (named && gains.objective.name.indexOf('load') === 0 ?
               'unit load step at the plant input' :
               gains.objective && gains.objective.reference) +
          ')'
    ]
  ]);
  var base = [['GA', gains, null]];
  ['ziegler_nichols', 'amigo', 'simc', 'paper_table3'].forEach(function (k) {
    if (gains.baselines && gains.baselines[k]) base.push([k, gains.baselines[k], k]);
  });
  table('baselines-table', ['rule', 'Kp', 'Ti [s]', 'Td [s]', 'b', 'ISE', 'Ms', ''], base.map(function (b) {
    var g = b[1], p = b[2] ? 'gains.baselines.' + b[2] + '.' : 'gains.';
    if (g.Kp === undefined) return [b[0], g.note || 'n/a', '', '', '', '', '', ''];
    var ise = b[2] ? g.ise : gains.objective.ise;
    return [b[0], cell(g.Kp, p + 'Kp'), cell(g.Ti, p + 'Ti'), cell(g.Td, p + 'Td'), cell(g.b, p + 'b'),
            cell(ise, b[2] ? p + 'ise' : 'gains.objective.ise'), cell(g.Ms, p + 'Ms'),
            g.Ms > gains.ms_limit ? 'Ms above the limit' : ''];
  }), 0);
  // @if /gains/objective/values
  // (Parts between @if and @endif are on the page only where that key is in the file; report.cpp.)
  // Every objective's value for the tuned controller and each baseline, on the nominal model;
  // the column of the objective tuned for is marked.
  var objectiveKeys = ['setpoint_ise', 'setpoint_iae', 'load_iae', 'load_ise', 'load_ie'];
  var objectiveHeads = ['set-point ISE', 'set-point IAE', 'load IAE', 'load ISE', 'load IE [s]'];
  var tunedFor = objectiveKeys.indexOf(String(gains.objective.name).replace(/-/g, '_'));
  document.getElementById('baselines-table').after(el('div', {id: 'objectives-table'}));
  table(
      'objectives-table',
      ['rule', 'objective (' + gains.objective.name + ')'].concat(
          objectiveHeads.map(function(h, i) {
            return i === tunedFor ? h + ' (tuned for)' : h;
          })),
      base.filter(function(b) {
            return !b[2] || b[1].values;
          })
          .map(function(b) {
            // The tuned controller's are in "objective", a baseline's beside its gains.
            var o = b[2] ? {value: b[1].objective_value, values: b[1].values} : gains.objective;
            var p = b[2] ? 'gains.baselines.' + b[2] + '.' : 'gains.objective.';
            return [b[0], cell(o.value, p + (b[2] ? 'objective_value' : 'value'))].concat(
                objectiveKeys.map(function(k) {
                  return cell(o.values[k], p + 'values.' + k);
                }));
          }),
      0);
  // @endif
  var notes = (gains.warnings || []).map(function (w) { return 'warning: ' + w; });
  var bounds = gains.bounds || {};
  notes.unshift('bounds: Kp (0, ' + fmt(bounds.Kp && bounds.Kp[1]) + '), Ti (0, ' + fmt(bounds.Ti && bounds.Ti[1]) +
                ' s), Td (0, ' + fmt(bounds.Td && bounds.Td[1]) + ' s), b (0, ' + fmt(bounds.b && bounds.b[1]) + ')' +
                '; active: ' + ((gains.active_bounds || []).map(function (a) {
                  return a.parameter + ' ' + a.side; }).join(', ') || 'none'));
  notes.forEach(function (n) {
    document.getElementById('bounds-note').appendChild(el('div', n.indexOf('warning') === 0 ? { 'class': 'warn' } : {}, n));
  });
  if (ga.history) {
    plot(
        'chart-ga',
        [line(
            ga.history.map(function(_, g) {
              return g;
            }),
            ga.history, 'best ' + objectiveLabel, {type: 'scatter', line: {shape: 'hv'}})],
        {
          title: 'GA convergence',
          xaxis: {title: 'generation'},
          yaxis: {title: 'best ' + objectiveLabel, type: 'log'}
        });
  }

  // @if /gains/tradeoff
  // The trade-off front: the objective reached under each Ms (or Mks) limit, the feasible
  // tunings joined, and the chosen controller at its own Ms (Mks) and objective.
  var front = gains.tradeoff, limitName = front.limit === 'mks' ? 'Mks' : 'Ms';
  var objectiveName = (gains.objective && gains.objective.name) || 'objective';
  var feasible = front.points.filter(function(p) {
    return p.feasible;
  });
  document.getElementById('chart-ga')
      .after(
          el('div', {'class': 'chart', id: 'chart-tradeoff'}), el('div', {id: 'tradeoff-table'}));
  plot(
      'chart-tradeoff',
      [
        {
          x: feasible.map(function(p) {
            return p.limit;
          }),
          y: feasible.map(function(p) {
            return p.objective;
          }),
          name: 'tuned under each ' + limitName + ' limit',
          type: 'scatter',
          mode: 'lines+markers',
          line: {color: colors[0]},
          text: feasible.map(function(p) {
            return 'Kp ' + fmt(p.Kp) + ', Ti ' + fmt(p.Ti) + ' s, Td ' + fmt(p.Td) + ' s, b ' +
                fmt(p.b) + '; Ms ' + fmt(p.Ms) + ', Mt ' + fmt(p.Mt) + ', Mks ' + fmt(p.Mks);
          })
        },
        {
          x: [front.chosen.value],
          y: [front.chosen.objective],
          name: 'chosen controller (at its ' + limitName + ' ' + fmt(front.chosen.value) +
              '; limit ' + fmt(front.chosen.limit) + ')',
          type: 'scatter',
          mode: 'markers',
          marker: {color: colors[1], size: 12, symbol: 'star'}
        }
      ],
      {
        title: 'Trade-off: ' + objectiveName + ' against the ' + limitName + ' limit',
        xaxis: {title: limitName + ' limit'},
        yaxis: {title: objectiveName}
      });
  table(
      'tradeoff-table',
      [
        limitName + ' limit', 'feasible', objectiveName, 'Ms', 'Mt', 'Mks', 'Kp', 'Ti [s]',
        'Td [s]', 'b', 'filter', 'Tf [s]'
      ],
      front.points.map(function(p, i) {
        var k = 'gains.tradeoff.points[' + i + '].';
        return [cell(p.limit, k + 'limit'), p.feasible ? 'yes' : 'no'].concat([
          'objective', 'Ms', 'Mt', 'Mks', 'Kp', 'Ti', 'Td', 'b', 'filter_order', 'Tf'
        ].map(function(f) {
          return cell(p[f], k + f);
        }));
      }));
  // @endif
  // ---- 5. Robustness
  var loops = [['continuous', analysis.loop, 'analysis.loop.'], ['sampled', analysis.sampled_loop, 'analysis.sampled_loop.']];
  table('margins-table', ['loop', 'stable', 'Ms', 'Mt', 'gain margin', 'phase margin [deg]', 'delay margin [s]',
                          'gain crossover [rad/s]'], loops.filter(function (l) { return l[1]; }).map(function (l) {
    var a = l[1], p = l[2];
    return [l[0], a.stable ? 'yes' : 'NO', cell(a.Ms, p + 'Ms'), cell(a.Mt, p + 'Mt'),
            cell(a.gain_margin, p + 'gain_margin'), cell(a.phase_margin_deg, p + 'phase_margin_deg'),
            cell(a.delay_margin_s, p + 'delay_margin_s'), cell(a.gain_crossover_rad_per_s, p + 'gain_crossover_rad_per_s')];
  }));
  // @if /analysis/loop/Mks
  // Mks = max |C S| (noise to control, u per unit of y) beside Mt: a column of its own table
  // moved into the margins table, so that its cells are made as every table's are.
  var marginRows = document.getElementById('margins-table').querySelectorAll('tr');
  document.getElementById('margins-table').after(el('div', {id: 'mks-column'}));
  table(
      'mks-column', ['Mks'],
      loops
          .filter(function(l) {
            return l[1];
          })
          .map(function(l) {
            return [cell(l[1].Mks, l[2] + 'Mks')];
          }));
  document.getElementById('mks-column').querySelectorAll('tr').forEach(function(r, i) {
    marginRows[i].insertBefore(r.firstChild, marginRows[i].children[4]);
  });
  document.getElementById('mks-column').remove();
  // @endif
  var cv = analysis.curves;
  if (cv) {
    var circle = [], n = 200, r = 1 / analysis.loop.Ms;
    var cx = [], cy = [];
    for (var i = 0; i <= n; ++i) { cx.push(-1 + r * Math.cos(2 * Math.PI * i / n)); cy.push(r * Math.sin(2 * Math.PI * i / n)); }
    circle.push(line(cv.nyquist_real, cv.nyquist_imag, 'L(jw)', { type: 'scatter', line: { color: colors[0] },
                     text: cv.frequency_rad_per_s.map(function (w) { return 'w = ' + fmt(w) + ' rad/s'; }) }));
    circle.push(line(cx, cy, '1/Ms circle', { type: 'scatter', line: { color: '#a4441b', dash: 'dot' } }));
    circle.push({ x: [-1], y: [0], name: '-1', type: 'scatter', mode: 'markers', marker: { color: '#d62728', size: 9, symbol: 'x' } });
    var sc = analysis.sampled_curves;
    if (sc) circle.splice(1, 0, line(sc.nyquist_real, sc.nyquist_imag, 'L(e^jwTs), sampled',
                                      { type: 'scatter', line: { color: colors[4], dash: 'dash' } }));
    // The view opens on what decides robustness: -1, the 1/Ms circle around it and the unit
    // circle, at equal scales (the axes' domain shrinks rather than the ranges growing);
    // Autoscale (or a second double-click) shows the whole curve.
    var reach = Math.max(1.25, 1 + r + 0.25);
    plot('chart-nyquist', circle, {
      title: 'Nyquist curve of L',
      xaxis: {title: 'Re L', range: [-reach, 1.25], constrain: 'domain'},
      yaxis: {
        title: 'Im L',
        range: [-1.25, 1.25],
        scaleanchor: 'x',
        scaleratio: 1,
        constrain: 'domain'
      }
    });
    plot(
        'chart-sensitivity',
        [
          line(
              cv.frequency_rad_per_s, cv.sensitivity_db, '|S|',
              {type: 'scatter', line: {color: colors[1]}}),
          line(
              cv.frequency_rad_per_s, cv.complementary_sensitivity_db, '|T|',
              {type: 'scatter', line: {color: colors[2]}}),
          line(
              cv.frequency_rad_per_s, cv.loop_magnitude_db, '|L|',
              {type: 'scatter', line: {color: colors[0], dash: 'dot'}})
        ]
            .concat(
                sc ?
                    [
                      line(
                          sc.frequency_rad_per_s, sc.sensitivity_db, '|S| sampled',
                          {type: 'scatter', line: {color: colors[1], dash: 'dash'}}),
                      line(
                          sc.frequency_rad_per_s, sc.complementary_sensitivity_db, '|T| sampled',
                          {type: 'scatter', line: {color: colors[2], dash: 'dash'}})
                    ] :
                    []),
        {
          title: 'Sensitivities |S| and |T|',
          xaxis: {type: 'log', title: 'frequency [rad/s]'},
          yaxis: {title: 'magnitude [dB]', range: [-40, 20]}
        });
  }

  // ---- 6. Tracking (the paper's Figs. 13 and 16)
  var step = analysis.step || {}, open = step.without_controller;
  var trows = [];
  if (step.ise !== undefined) trows.push(['with controller', cell(step.ise, 'analysis.step.ise'), cell(step.iae, 'analysis.step.iae'),
                                         cell(step.overshoot_percent, 'analysis.step.overshoot_percent'),
                                         cell(step.rise_time_s, 'analysis.step.rise_time_s'), cell(step.settling_time_s, 'analysis.step.settling_time_s')]);
  if (open) trows.push(['without controller (r/K)', cell(open.ise, 'analysis.step.without_controller.ise'), cell(open.iae),
                        cell(open.overshoot_percent), cell(open.rise_time_s), cell(open.settling_time_s)]);
  table('tracking-table', ['loop', 'ISE', 'IAE', 'overshoot [%]', 'rise time [s]', 'settling time [s]'], trows);
  // @if /analysis/load_response
  // The load-disturbance response beside the set-point one: r = 0 and a unit step load at
  // the plant input from t = 0 (the loop the tuner's load objectives score).
  var load = analysis.load_response, lk = 'analysis.load_response.';
  document.getElementById('tracking-table').after(el('div', {id: 'load-table'}));
  table(
      'load-table',
      ['unit load step at the plant input', 'ISE', 'IAE', 'IE [s]', 'peak |y|', 'peak at [s]'],
      [load.diverges ? ['diverges (unstable)', '', '', '', '', ''] : [
        'with controller', cell(load.ise, lk + 'ise'), cell(load.iae, lk + 'iae'),
        cell(load.ie, lk + 'ie'), cell(load.peak_abs_y, lk + 'peak_abs_y'),
        cell(load.peak_time_s, lk + 'peak_time_s')
      ]]);
  if (load.series) {
    var pair = el('div', {'class': 'grid'}),
        setpointChart = document.getElementById('chart-tracking');
    setpointChart.before(pair);
    pair.appendChild(setpointChart);
    pair.appendChild(el('div', {'class': 'chart', id: 'chart-load'}));
    plot(
        'chart-load',
        [
          line(
              load.series.time_s, load.series.u, 'u',
              {yaxis: 'y2', line: {color: colors[3], width: 1}}),
          line(
              load.series.time_s, load.series.y, 'y (IAE ' + fmt(load.iae) + ')',
              {line: {color: colors[0]}})
        ],
        {
          title: 'Load step at the plant input (r = 0)',
          xaxis: {title: 'time [s]', anchor: 'y2'},
          yaxis: {title: 'y', domain: [0.38, 1]},
          yaxis2: {title: 'u', domain: [0, 0.3]}
        });
  }
  // @endif
  if (step.series) {
    var s = step.series, tr = [line(s.time_s, s.r, 'reference', { line: { color: '#000', dash: 'dash' } }),
                               line(s.time_s, s.y, 'with controller (ISE ' + fmt(step.ise) + ')', { line: { color: colors[0] } })];
    if (open && open.series) tr.push(line(open.series.time_s, open.series.y, 'without controller (ISE ' + fmt(open.ise) + ')',
                                          { line: { color: '#7f7f7f' } }));
    plot('chart-tracking', tr, { title: 'Closed-loop response', xaxis: { title: 'time [s]' }, yaxis: { title: 'y' } });
    plot('chart-control', [line(s.time_s, s.u, 'u', { line: { color: colors[3] } })],
         { title: 'Control signal', xaxis: { title: 'time [s]' }, yaxis: { title: 'u' } });
  }

  // ---- 7. Provenance
  document.getElementById('provenance-json').textContent = JSON.stringify(run, null, 2);

  // ---- Self-check for the browser test
  function finish() {
    var charts = Array.prototype.slice.call(document.querySelectorAll('.chart'));
    var drawn = charts.map(function (c) {
      var svg = c.querySelector('svg.main-svg'), box = svg ? svg.getBoundingClientRect() : { width: 0, height: 0 };
      var canvas = c.querySelector('canvas');
      // The title's and the toolbar's boxes (they must not overlap) and the axes' ranges with
      // their scales [px per unit] as drawn.
      var rect = function(e) {
        if (!e) return null;
        var b = e.getBoundingClientRect();
        return {left: b.left, top: b.top, right: b.right, bottom: b.bottom};
      };
      var axes = {};
      ['xaxis', 'yaxis'].forEach(function(a) {
        var ax = c._fullLayout && c._fullLayout[a];
        if (ax && ax.range)
          axes[a] = {
            range: ax.range,
            type: ax.type,
            px_per_unit: ax._length / Math.abs(ax.range[1] - ax.range[0])
          };
      });
      return {
        id: c.id,
        section: c.closest('section').id,
        width: box.width,
        height: box.height,
        traces: c.data ? c.data.length : 0,
        canvas: !!canvas,
        title: rect(c.querySelector('.gtitle')),
        toolbar: rect(c.querySelector('.modebar')),
        axes: axes
      };
    });
    // @if /gains/tradeoff
    // The trade-off chart's traces and axis titles as drawn, for the browser test to compare
    // with gains.json.
    drawn.forEach(function(d, i) {
      if (d.id !== 'chart-tradeoff') return;
      d.data = charts[i].data.map(function(t) {
        return {name: t.name, x: t.x, y: t.y};
      });
      d.axis_titles = ['xaxis', 'yaxis'].map(function(a) {
        return charts[i]._fullLayout[a].title.text;
      });
    });
    // @endif
    var resources = performance.getEntriesByType('resource').map(function (r) { return r.name; });
    document.body.setAttribute('data-status', JSON.stringify({
      charts: drawn,
      errors: window.identuneErrors,
      resources: resources,
      summary: document.getElementById('data-summary').textContent
    }));
  }
  Promise.all(pending).then(finish, function (e) { window.identuneErrors.push(String(e)); finish(); });
})();
