#!/usr/bin/env python3
"""Compare two output trees (tools/issue14_outputs.sh) column by column: for every CSV, the
columns both have, rows matched by (sample, controller) where present. New columns and rows
are listed, not counted as differences. Usage: python3 tools/compare_columns.py A B"""
import csv,os,sys
A,B=sys.argv[1],sys.argv[2]
bad=0; n=0
for root,_,files in os.walk(A):
    for f in files:
        if not f.endswith('.csv'): continue
        pa=os.path.join(root,f); pb=os.path.join(B,os.path.relpath(pa,A))
        if not os.path.exists(pb): print('missing',pb); bad+=1; continue
        ra=list(csv.reader(open(pa))); rb=list(csv.reader(open(pb)))
        ha,hb=ra[0],rb[0]
        common=[c for c in ha if c in hb]
        ia=[ha.index(c) for c in common]; ib=[hb.index(c) for c in common]
        key = 'controller' if 'controller' in common else None
        if key:
            ka=ha.index(key); kb=hb.index(key)
            sk=[c for c in ('sample',) if c in common]
            def k(r,h): return tuple(r[h.index(c)] for c in sk+['controller'])
            da={k(r,ha):r for r in ra[1:]}; db={k(r,hb):r for r in rb[1:]}
            rows=[(da[x],db[x]) for x in da if x in db]
            extra=[x for x in db if x not in da]
        else:
            rows=list(zip(ra[1:],rb[1:])); extra=[]
            if len(ra)!=len(rb): print('rowcount',pa,len(ra),len(rb)); bad+=1
        diff=0
        for x,y in rows:
            if [x[i] for i in ia]!=[y[j] for j in ib]: diff+=1
        n+=1
        new=[c for c in hb if c not in ha]
        if diff: print(f'{os.path.relpath(pa,A)}: {diff} rows differ in common columns'); bad+=1
        elif new or extra: print(f'{os.path.relpath(pa,A)}: identical in common columns; new columns {new}; new rows {len(extra)}')
print('files',n,'with differences',bad)
