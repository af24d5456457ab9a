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
