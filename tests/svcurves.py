"""svcurves.py SVBRDF_DUMP: each pixel's curve, sum_j w_j rho_j, as the afs-dump TSV
of a rho frame (afs-pack reads it back), so an svBRDF's pixels can be compared
with curves by metric."""
import sys
fr=[];cur=[]
for l in open(sys.argv[1]).read().split('\n'):
    if not l.strip():
        if cur: fr.append(cur); cur=[]
        continue
    cur.append(l.split('\t'))
if cur: fr.append(cur)
basis={}
for r in fr[0][1:]:
    basis.setdefault(int(r[0]),[]).append([float(x) for x in r[2:]])
M=len(basis); nh=len(basis[0])
print("material\ttheta_h\tR\tG\tB")
for p,r in enumerate(fr[1][1:]):
    w=[float(x) for x in r[2:]]
    for t in range(nh):
        print("%d\t%d\t%s"%(p,t,"\t".join("%.17g"%sum(w[j]*basis[j][t][c] for j in range(M)) for c in range(3))))
