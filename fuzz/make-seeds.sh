#!/usr/bin/env bash
# Writes the fuzz targets' seed corpus (fuzz/corpus/<target>/) from the built-in example and
# small hand-made inputs. Run from the repository root after `cargo build`.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/debug/cspace
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
corpus=fuzz/corpus
mkdir -p $corpus/{npz,stl,obj,path_csv,scene,xacro,xacro_expression,checkpoint,store}

$bin example double-turret --out "$work/dt" >/dev/null
sed -i 's/^step = 2/step = 30/; s/^end = 60/end = 50/' "$work/dt/task.toml"
sed -i 's/^point_spacing = 0.005/point_spacing = 0.02/; s/^safe_distance = 0.005/safe_distance = 0.02/' "$work/dt/task.toml"
$bin compute "$work/dt/task.toml" --out $corpus/npz/double_turret.npz --quiet >/dev/null
$bin compute "$work/dt/task.toml" --out $corpus/npz/reference.npz --engine reference --quiet >/dev/null
cp "$work/dt/meshes/g1.stl" $corpus/stl/g1.stl

cat > $corpus/stl/ascii.stl <<'STL'
solid tri
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
endsolid tri
STL
cat > $corpus/obj/quad.obj <<'OBJ'
# a quad and a triangle
mtllib none.mtl
o part
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vn 0 0 1
vt 0 0
usemtl steel
f 1/1/1 2/1/1 3/1/1 4/1/1
f -1//1 -2//1 -3//1
l 1 2
OBJ
printf 'time,a,b,c\n0,1,2,3\n0.5,1.5,2.5,3.5\n' > $corpus/path_csv/timed.csv
printf 'c,a,b\n# comment\n\n3,1,2\n' > $corpus/path_csv/reordered.csv
printf '1,2,3\n4,5,6\n' > $corpus/path_csv/plain.csv

{
  cat <<'TASK'
robot = "robot.urdf"
safe_distance = 0.05
point_spacing = 0.05

[[axis]]
joint = "j1"
start = -90
end = 90
step = 30

[joints]
j2 = 10

[collision]
disable = [["base", "tip"]]
TASK
  printf '\n@@@@ robot.urdf\n'
  cat <<'URDF'
<robot name="arm">
  <link name="base"><collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0.3 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.5"/></geometry></collision></link>
  <link name="tip"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
  <link name="wall"><collision><origin xyz="0.5 0.5 0"/><geometry><box size="0.1 0.5 0.5"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="arm"/><child link="tip"/><origin xyz="0.6 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="fix" type="fixed"><parent link="base"/><child link="wall"/></joint>
  <joint name="m" type="prismatic"><parent link="tip"/><child link="extra"/><mimic joint="j2" multiplier="0.01" offset="0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <link name="extra"/>
</robot>
URDF
} > $corpus/scene/arm.txt
cat > $corpus/xacro/macros.xacro <<'XACRO'
<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="side" default="left"/>
  <xacro:property name="width" value="0.5"/>
  <xacro:property name="half" value="${width / 2}"/>
  <xacro:property name="fmt" value="l{}"/>
  <xacro:property name="shape"><box size="1 2 3"/></xacro:property>
  <xacro:macro name="wheel" params="name r:=0.1 xyz:='0 0 0' *origin **extra">
    <xacro:property name="x" value="${xyz.split(' ')[0]}"/>
    <link name="${name}_wheel" r="${r * 2 if 'l' in name else r ** 2}" x="${float(x) + pi}">
      <xacro:insert_block name="origin"/>
      <xacro:insert_block name="extra"/>
      <xacro:property name="seen" value="${name}" scope="parent"/>
    </link>
  </xacro:macro>
  <xacro:wheel name="$(arg side)"><origin xyz="0 ${half} 0"/><extra><visual/></extra></xacro:wheel>
  <link name="after_${seen}"><xacro:insert_block name="shape"/></link>
  <xacro:macro name="each" params="others:=^">
    <xacro:if value="${others}">
      <pair b="${others.pop(0)}"/>
      <xacro:each/>
    </xacro:if>
  </xacro:macro>
  <xacro:macro name="all" params="others"><xacro:each/></xacro:macro>
  <xacro:all others="${[fmt.format(i) for i in python.range(3) if i != 1]}"/>
  <xacro:element xacro:name="joint" name="j"><xacro:attribute name="type" value="fixed"/></xacro:element>
  <xacro:unless value="${len([1, 2]) == 3 or not True}"><link name="kept" d="${dict(a=[1, 2])['a'][-1]}"/></xacro:unless>
</robot>
XACRO
{
  cat <<'XACRO'
<robot name="y" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="c" value="${xacro.load_yaml('c.yaml')}" lazy_eval="false"/>
  <limit upper="${c.j1.max}" lower="${c['j1']['min']}" n="${len(c)}" s="${'%s-%.2f' % ('a', c.j1.max)}"/>
</robot>
XACRO
  printf '\n@@@@ c.yaml\n'
  printf 'j1:\n  max: !degrees 180\n  min: -1.5\n  list: [1, 2.5, "x"]\n'
} > $corpus/xacro/yaml.txt
# The expression evaluator: expressions of the kinds real descriptions use, and runaways.
printf '%s' "'%05d-{:>6.2f}' % 3 + '{:>6.2f}'.format(pi)" > $corpus/xacro_expression/format.txt
printf '%s' "[x * 2 for x in others if x > 1] + list(d.keys())" > $corpus/xacro_expression/comprehension.txt
printf '%s' "float(xyz.split(' ')[0]) ** 2 if len(xyz) > 3 else -(1 // 2)" > $corpus/xacro_expression/conditional.txt
printf '%s' "len(str([[0]*(2**10)]*(2**10)))" > $corpus/xacro_expression/nested_repeat.txt
# A checkpoint piece of 6 cells saved under the key "k" by the point-cloud method, preceded
# by the cell count asked for (two bytes, little-endian).
python3 - "$corpus/checkpoint/piece.bin" <<'PY'
import hashlib, json, sys
cells = bytes([0, 1, 1, 0, 0, 1])
header = {"key": "k", "method": "point-cloud", "cells": len(cells),
          "sha256": hashlib.sha256(cells).hexdigest(), "work": {"exact_checks": 4, "certified_boxes": 1}}
with open(sys.argv[1], "wb") as f:
    f.write(len(cells).to_bytes(2, "little") + b"cspace-factor 2\n" + json.dumps(header).encode() + b"\n" + cells)
PY
# Store alterations: the first byte picks a file and how (below 128: replaced by the rest;
# from 128: swapped with the file the next byte picks).
printf '\x00{"zarr_format":3}' > $corpus/store/replace_first.bin
printf '\x05garbage' > $corpus/store/replace_chunk.bin
printf '\x83\x04' > $corpus/store/swap.bin
printf '\x01' > $corpus/store/empty.bin
ls -la $corpus/*
# The Collada seed (fuzz/corpus/collada/triangle.dae) is written by hand: one triangle in
# centimetres under a node with a matrix.
