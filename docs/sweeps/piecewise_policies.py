"""The piece-wise policy table of docs/paper.md. Run from the repository root after `cargo build`: python3 docs/sweeps/piecewise_policies.py"""
import json, subprocess
G='./target/debug/granmod'
lin=['--kn','1e5','--ks','28571.428571428572']
cases=[('lmp_hooke_history','fixtures/lmp_hooke_history/packing.dump.gz',lin),
('lmp_hooke_frictionless','fixtures/lmp_hooke_frictionless/packing.dump.gz',['--kn','1e5','--ks','0']),
('lmp_bidisperse','fixtures/lmp_bidisperse/packing.dump.gz',lin),
('lmp_triclinic','fixtures/lmp_triclinic/packing.dump.gz',lin),
('lmp_2d_disks','fixtures/lmp_2d_disks/packing.dump',lin),
('liggghts_hertz','fixtures/liggghts_hertz/packing.dump.gz',['--hertz','1e7:0.3'])]
pols=['pinv','exclude','regularize:1e-3','regularize:1e-1']
ratt=[['--remove-rattlers'],['--remove-rattlers','--rattler-min','3'],['--remove-rattlers','--rattler-min','4']]
print('| fixture | network | best fit | '+' | '.join('`%s`'%p for p in pols)+' | rattlers out (default) | `--rattler-min 3` | `--rattler-min 4` |')
print('|---|---|---|'+'---|'*(len(pols)+3))
for name,f,law in cases:
    row=[]
    j=json.loads(subprocess.run([G,'analyze',f]+law+['--estimates','best-fit,network','--json'],capture_output=True,text=True).stdout)
    net=j['estimates']['network']['moduli']['youngs']; bf=j['estimates']['best_fit']['moduli']['youngs']
    for p in pols:
        out=subprocess.run([G,'analyze',f]+law+['--estimates','piecewise','--local-policy',p,'--json'],capture_output=True,text=True)
        j=json.loads(out.stdout); e=j['estimates']['piecewise']
        c=j['local_fabrics']['counts']
        row.append('%.4g (%.2f)'%(e['moduli']['youngs'],e['anisotropy']))
    for r in ratt:
        j=json.loads(subprocess.run([G,'analyze',f]+law+['--estimates','piecewise','--json']+r,capture_output=True,text=True).stdout)
        e=j['estimates']['piecewise']; row.append('%.4g (%.2f)'%(e['moduli']['youngs'],e['anisotropy']))
    print('| `%s` (%d singular, %d ill-cond.) | %.4g | %.4g | %s |'%(name,c['singular'],c['ill_conditioned'],net,bf,' | '.join(row)))
