#!/usr/bin/env python3
"""scripts/function-lengths.py REPO [N] — the N longest functions of a checkout's C++ code
(non-test, non-fuzz, non-example), counted from the signature line to the closing brace in
column 0 (functions defined inside a class body are not counted: they are short here).
Used for issue 10's before/after numbers: `python3 scripts/function-lengths.py . 10`."""
import sys,re,subprocess,os
root=sys.argv[1]
files=subprocess.run(['git','-C',root,'ls-files','*.cpp','*.hpp'],capture_output=True,text=True).stdout.split()
res=[]
for f in files:
    if '/tests/' in f or f.startswith('fuzz/') or f.startswith('examples/'): continue
    L=open(os.path.join(root,f),errors='replace').read().split('\n')
    i=0
    while i<len(L):
        line=L[i]
        if re.match(r'^[A-Za-z].*\(.*',line) and not line.startswith(('namespace','using','struct','class','enum','template','#','//','}','typedef','return')) and ';' not in line.split('//')[0]:
            # find opening brace at end of this or following lines (signature may span)
            j=i
            while j<len(L) and not L[j].rstrip().endswith('{') and ';' not in L[j]: j+=1
            if j<len(L) and L[j].rstrip().endswith('{'):
                k=j+1
                while k<len(L) and not L[k].startswith('}'): k+=1
                name=re.sub(r'\s+',' ',line.strip())[:90]
                res.append((k-i+1,f,name))
                i=k
        i+=1
res.sort(reverse=True)
for n,f,name in res[:int(sys.argv[2]) if len(sys.argv)>2 else 10]: print(n,f,name)
