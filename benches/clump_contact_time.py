#!/usr/bin/env python3
# BENCHMARKS.md 8.2: for each template of a material, the undamped Hertz duration of a contact at
# its tip spheres with the clump's effective mass there (rotation included, bounded from below by
# the lever arm over the smallest principal inertia), against the Rayleigh time of its smallest
# sphere, which sets the step. Mass properties by Monte Carlo (seeded). Usage:
# benches/clump_contact_time.py [MATERIAL.json] (L = 10 mm, v = 3 m/s, E = 5e8 Pa: the defaults' softened gravel).
import json, math, random, sys
d=json.load(open(sys.argv[1] if len(sys.argv) > 1 else 'examples/materials/m2.json'))
rho=2650; E=5e10*0.01; nu=0.25; G=E/(2*(1+nu)); v=3.0
Es=E/(2*(1-nu**2))
def tH(rs,ms):
    dm=(15*ms*v*v/(16*Es*math.sqrt(rs)))**0.4
    return 2.943275*dm/v
def TR(r): return math.pi*r*math.sqrt(rho/G)/(0.1631*nu+0.8766)
L=0.010
random.seed(1)
def eig3min(I):
    # smallest eigenvalue of a symmetric 3x3 (closed form)
    a,b,c=I[0][0],I[1][1],I[2][2]; d_,e,f=I[0][1],I[1][2],I[0][2]
    p1=d_*d_+e*e+f*f
    q=(a+b+c)/3
    p2=(a-q)**2+(b-q)**2+(c-q)**2+2*p1
    p=math.sqrt(p2/6)
    B=[[(I[i][j]-(q if i==j else 0))/p for j in range(3)] for i in range(3)]
    detB=(B[0][0]*(B[1][1]*B[2][2]-B[1][2]*B[2][1])-B[0][1]*(B[1][0]*B[2][2]-B[1][2]*B[2][0])+B[0][2]*(B[1][0]*B[2][1]-B[1][1]*B[2][0]))
    r=max(-1,min(1,detB/2))
    phi=math.acos(r)/3
    return q+2*p*math.cos(phi+2*math.pi/3)
for c in d['clumps']:
    S=[[x*L for x in s] for s in c['spheres']]
    lo=[min(s[k]-s[3] for s in S) for k in range(3)]; hi=[max(s[k]+s[3] for s in S) for k in range(3)]
    box=(hi[0]-lo[0])*(hi[1]-lo[1])*(hi[2]-lo[2])
    pts=[]; N=60000
    for _ in range(N):
        p=[random.uniform(lo[k],hi[k]) for k in range(3)]
        if any((p[0]-s[0])**2+(p[1]-s[1])**2+(p[2]-s[2])**2<=s[3]**2 for s in S): pts.append(p)
    vol=box*len(pts)/N; M=rho*vol
    cm=[sum(p[k] for p in pts)/len(pts) for k in range(3)]
    X=[[p[k]-cm[k] for k in range(3)] for p in pts]
    I=[[0]*3 for _ in range(3)]
    for i in range(3):
        for j in range(3):
            m=sum(x[i]*x[j] for x in X)/len(X)
            I[i][j]=-M*m
    tr=sum(sum(x[k]**2 for k in range(3)) for x in X)/len(X)
    for i in range(3): I[i][i]+=M*tr
    Imin=eig3min(I)
    rs=min(s[3] for s in S)
    best=min(tH(s[3]/2, 1/(1/M+(math.dist(s[:3],cm)+s[3])**2/Imin)/2) for s in S)
    bestw=min(tH(s[3], 1/(1/M+(math.dist(s[:3],cm)+s[3])**2/Imin)) for s in S)
    old=min(TR(rs), tH(rs/2,M/2))
    print("%s r_min/L %.3f T_R %.3e tH(M) %.3e tH(m_eff) pair %.3e wall %.3e  ratio %.2f"%(c['name'],rs/L,TR(rs),tH(rs/2,M/2),best,bestw,min(best,bestw)/old))
