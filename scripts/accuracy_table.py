# Prints README "Accuracy"'s table from out/accuracy/accuracy_{accurate,paper}.json.
import json, sys
d = sys.argv[1] if len(sys.argv) > 1 else 'out/accuracy'
A = {p: json.load(open(f'{d}/accuracy_{p}.json')) for p in ('accurate', 'paper')}
def cell(s, key, unit_fmt='{:.2f}'):
    m = s.get(key)
    if m is None: return '-'
    return (unit_fmt + ' / ' + unit_fmt).format(m['median'], m['p90'])
rows = []
rows.append('| where | measured | target | accurate (default) | paper |')
rows.append('|---|---|---|---|---|')
def add(kind, cls, label, key, target, fmt='{:.2f}'):
    a = A['accurate'][kind]['classes'][cls]; p = A['paper'][kind]['classes'][cls]
    rows.append(f'| {label} | {key} | {target} | {cell(a, key, fmt)} | {cell(p, key, fmt)} |')
for cls, name in [('ground', 'open ground'), ('rock_top', 'rock tops'), ('ridge', 'ridges'), ('gap', 'gaps'), ('saddle', 'saddles'), ('all', 'all')]:
    n = A['accurate']['auto']['classes'][cls]['n']; npap = A['paper']['auto']['classes'][cls]['n']
    add('auto', cls, f'auto, {name} ({n} / {npap})', 'normal_deg', '0.5 / 2' if cls == 'all' else '')
for key, t in [('dong_deg', ''), ('kmin_abs', '0.3 / 1.5'), ('kmax_abs', '0.3 / 1.5'), ('vertex_mm', '1 (median)')]:
    add('auto', 'all', 'auto, all', key, t)
for cls, name in [('ground', 'open ground'), ('rock_top', 'rock tops'), ('ridge', 'ridges'), ('gap', 'gaps'), ('saddle', 'saddles'), ('all', 'all')]:
    n = A['accurate']['human']['classes'][cls]['n']
    add('human', cls, f'footsteps, {name} ({n})', 'vertex_mm', '5 (median)' if cls == 'all' else '', '{:.1f}')
    add('human', cls, f'footsteps, {name} ({n})', 'dong_deg', '1 (median)' if cls == 'all' else '')
print('\n'.join(rows))
ev = {p: (A[p]['auto']['evaluated'], A[p]['auto']['not_evaluated']) for p in A}
print()
print('valid / not valid auto patches:', ev)
