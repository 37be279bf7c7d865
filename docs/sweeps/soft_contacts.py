"""The soft-contact policy sweep of docs/soft-contacts.md. Run from the repository root after `cargo build`: python3 docs/sweeps/soft_contacts.py"""
import json, subprocess, sys
G='./target/debug/granmod'
cases={
 'liggghts_hertz (--hertz 1e7:0.3 --contact-tol 1e-6)': ['fixtures/liggghts_hertz/packing.dump.gz','--hertz','1e7:0.3','--contact-tol','1e-6'],
 'lmp_bidisperse (engine list, --hertz-lammps 1e5,28571.43)': ['fixtures/lmp_bidisperse/packing.dump.gz','--contacts-from','fixtures/lmp_bidisperse/contacts.dump.gz','--hertz-lammps','1e5,28571.43'],
}
pols=['keep','drop:1e-6','drop:1e-5','drop:1e-4','drop:1e-3','drop:1e-2','drop:1e-1','clamp:1e-3','clamp:1e-2']
for name,args in cases.items():
    print('##',name)
    j=json.loads(subprocess.run([G,'analyze']+args+['--estimates','voigt,best-fit,piecewise,network','--json'],capture_output=True,text=True).stdout)
    est=j['estimates']
    print('voigt E %.4g, network E %.4g (G %.4g)'%(est['voigt']['moduli']['youngs'],est['network']['moduli']['youngs'],est['network']['moduli']['shear']))
    print('| policy | below floor | best-fit E | best-fit G | aniso | piece-wise E | aniso |')
    for p in pols:
        j=json.loads(subprocess.run([G,'analyze']+args+['--estimates','best-fit,piecewise','--soft-contacts',p,'--json'],capture_output=True,text=True).stdout)
        b=j['estimates']['best_fit']; pw=j['estimates']['piecewise']
        print('| %s | %d | %.4g | %.4g | %.3f | %.4g | %.3f |'%(p,b['contacts_used']['below_floor'],b['moduli']['youngs'],b['moduli']['shear'],b['anisotropy'],pw['moduli']['youngs'],pw['anisotropy']))
